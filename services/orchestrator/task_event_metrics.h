// The orchestrator's domain metrics, taken from the task events as EventLog stores them (every event of
// every task passes through EventLog::Append, so no code in the loop itself counts anything):
//
//   exs2d_tasks_started_total                          counter    TaskAccepted
//   exs2d_tasks_finished_total{status}                 counter    TaskFinished (SUCCEEDED, FAILED, ...)
//   exs2d_task_rounds{status}                          histogram  rounds a finished task executed
//   exs2d_task_stage_seconds{stage}                    histogram  per finished task, wall time in each stage
//                                                                 (capture, describe, generate, ground, plan,
//                                                                 execute, evaluate)
//   exs2d_task_wall_seconds{status}                    histogram  whole task
//   exs2d_task_reward                                  histogram  reward in [0, 1] where the cell evaluates it
//   exs2d_rounds_executed_total                        counter    RoundExecuted
//   exs2d_subtask_events_total{event}                  counter    done, retried, failed
//   exs2d_arms_dropped_total{arm}                      counter    an arm left the task after a fault
//
// Thread-safety: thread-safe (the registry is).
#ifndef EXS2D_SERVICES_ORCHESTRATOR_TASK_EVENT_METRICS_H_
#define EXS2D_SERVICES_ORCHESTRATOR_TASK_EVENT_METRICS_H_

#include "common/metrics/metric_registry.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"

namespace exs2d::orchestrator {

// Counts `event` into `registry` (the process-wide one by default).
void RecordTaskEventMetrics(const v1::TaskEvent& event,
                            metrics::MetricRegistry& registry = metrics::MetricRegistry::Default());

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_TASK_EVENT_METRICS_H_
