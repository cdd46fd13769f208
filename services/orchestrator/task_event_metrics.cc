#include "services/orchestrator/task_event_metrics.h"

#include <string>

namespace exs2d::orchestrator {
namespace {

// "TASK_STATUS_SUCCEEDED" -> "SUCCEEDED".
std::string StatusLabel(v1::TaskStatus status) {
  std::string name = v1::TaskStatus_Name(status);
  constexpr char kPrefix[] = "TASK_STATUS_";
  if (name.rfind(kPrefix, 0) == 0) name = name.substr(sizeof(kPrefix) - 1);
  return name.empty() ? "UNKNOWN" : name;
}

}  // namespace

void RecordTaskEventMetrics(const v1::TaskEvent& event, metrics::MetricRegistry& registry) {
  switch (event.event_case()) {
    case v1::TaskEvent::kAccepted:
      registry.AddCounter("exs2d_tasks_started_total", "Tasks accepted (TaskAccepted events).").Get().Increment();
      break;
    case v1::TaskEvent::kRoundExecuted:
      registry.AddCounter("exs2d_rounds_executed_total", "Dual-arm rounds executed.").Get().Increment();
      break;
    case v1::TaskEvent::kSubtaskDone:
    case v1::TaskEvent::kSubtaskRetried:
    case v1::TaskEvent::kSubtaskFailed: {
      const char* name = event.has_subtask_done() ? "done" : event.has_subtask_retried() ? "retried" : "failed";
      registry.AddCounter("exs2d_subtask_events_total", "Subtasks done, retried and failed.", {"event"})
          .WithLabels({name})
          .Increment();
      break;
    }
    case v1::TaskEvent::kArmDropped:
      registry.AddCounter("exs2d_arms_dropped_total", "Arms that left a task after a fault.", {"arm"})
          .WithLabels({event.arm_dropped().arm()})
          .Increment();
      break;
    case v1::TaskEvent::kFinished: {
      const v1::TaskFinished& finished = event.finished();
      const std::string status = StatusLabel(finished.status());
      const v1::TaskMetrics& task = finished.metrics();
      registry.AddCounter("exs2d_tasks_finished_total", "Tasks finished, by final status.", {"status"})
          .WithLabels({status})
          .Increment();
      registry
          .AddHistogram("exs2d_task_rounds", "Rounds a finished task executed.", {"status"},
                        metrics::SmallCountBuckets())
          .WithLabels({status})
          .Observe(task.rounds());
      registry
          .AddHistogram("exs2d_task_wall_seconds", "Wall time of finished tasks, seconds.", {"status"},
                        metrics::LatencyBucketsSeconds())
          .WithLabels({status})
          .Observe(task.wall_time_s());
      metrics::MetricFamily<metrics::Histogram>& stages =
          registry.AddHistogram("exs2d_task_stage_seconds", "Wall time per stage of each finished task, seconds.",
                                {"stage"}, metrics::LatencyBucketsSeconds());
      for (const v1::StageTime& stage : task.stage_times()) stages.WithLabels({stage.stage()}).Observe(stage.seconds());
      if (task.reward_available()) {
        registry
            .AddHistogram("exs2d_task_reward", "Reward of finished tasks where the cell evaluates it.", {},
                          {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99, 1.0})
            .Get()
            .Observe(task.reward());
      }
      break;
    }
    default:
      break;
  }
}

}  // namespace exs2d::orchestrator
