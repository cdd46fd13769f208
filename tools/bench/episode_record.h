// One benchmark episode as the bench records it: what was run (configuration, family, seed, split) and what
// the orchestrator's final TaskFinished reported (reward, rounds, lower bound, Cost, time per stage), plus
// what the client saw on the event stream (single-arm fallback rounds, retry and failure reasons).
//
// Units: seconds, meters. Success follows Ravens: reward_available and reward >= kSuccessReward.
// JSON: one object per episode (EpisodeRecordToJson / EpisodeRecordFromJson), the lines of episodes.jsonl.
//
// Thread-safety: plain value. Errors: EpisodeRecordFromJson returns INVALID_ARGUMENT naming the field.
#ifndef EXS2D_TOOLS_BENCH_EPISODE_RECORD_H_
#define EXS2D_TOOLS_BENCH_EPISODE_RECORD_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace exs2d::bench {

// Ravens' done() threshold: an episode succeeds when its cumulative reward reaches this.
inline constexpr double kSuccessReward = 0.99;

// The closed-loop stages of TaskMetrics.stage_times, in loop order.
const std::vector<std::string>& StageNames();
// The stages that are neither arm motion ("execute") nor simulation scoring ("evaluate"): the per-round
// overhead of observation, grounding, generation and coordination (see summary.h).
const std::vector<std::string>& OverheadStageNames();

struct EpisodeRecord {
  // What was run.
  std::string config;  // BenchConfig::name.
  std::string family;
  uint64_t seed = 0;
  std::string split;  // "train" or "eval".
  // The grounding backend the stack ran with ("classical", "learned", "oracle"; tools/bench.sh --grounder).
  // Empty in records written before it was recorded.
  std::string grounder;

  // Outcome. `finished` is false when the stream ended without TaskFinished (then `error` says why).
  bool finished = false;
  std::string task_id;
  std::string status;  // "SUCCEEDED", "FAILED", ... (TaskStatus without its prefix); "ERROR" when !finished.
  std::string status_message;
  std::string error;  // gRPC error of the call, if any.

  // TaskMetrics.
  double reward = 0.0;
  bool reward_available = false;
  uint32_t rounds = 0;
  uint32_t rounds_lower_bound = 0;  // The orchestrator's, from the generated DAG alone (count, precedence).
  // The episode's physical bound (physical_bound.h: ground truth and each arm's reach); 0 when not computed.
  uint32_t rounds_physical_bound = 0;
  // The reach-aware bound with reach decided by closed-form IK (reach_bound_analytic.h), independent of the
  // planner's numerical IK filter; 0 when not computed.
  uint32_t rounds_reach_bound = 0;
  // The paper's single-arm plan of the episode: how many pick-and-place actions one arm at a time needs for
  // its ground-truth subtasks (one per subtask, two for a subtask no single arm does end to end: a handoff).
  // 0 when not computed (no cell file).
  uint32_t single_arm_steps = 0;
  double cost_m = 0.0;
  uint32_t subtasks_total = 0;
  uint32_t subtasks_done = 0;
  uint32_t subtasks_failed = 0;
  uint32_t retries = 0;
  std::map<std::string, double> stage_seconds;
  double wall_time_s = 0.0;
  double motion_time_s = 0.0;

  // From the event stream.
  uint32_t fallback_rounds = 0;               // RoundPlanned.single_arm_fallback.
  std::vector<std::string> fallback_reasons;  // Distinct RoundPlanned.fallback_reason values.
  std::vector<std::string> subtask_failures;  // SubtaskFailed.reason, in order.
  std::vector<std::string> retry_reasons;     // SubtaskRetried.reason, in order.
  double client_wall_s = 0.0;                 // Call duration seen by the bench.

  bool Success() const { return finished && reward_available && reward >= kSuccessReward; }
  // The partial-credit reward the paper's SR averages: 0 for an episode without a reward.
  double PartialReward() const { return finished && reward_available ? reward : 0.0; }
  // Steps by the paper's rule (§V-A): the rounds executed when the episode succeeded; for a failed one the
  // single-arm plan's step count (single_arm_steps; the generated subtask count when that is unknown, and
  // never fewer than the rounds it executed), so a failure is not rewarded with a low count.
  uint32_t PaperSteps() const;
  // Empty on success; otherwise the most specific reason known (call error, task status message, first
  // failed subtask, or the reward shortfall).
  std::string FailureReason() const;
  double StageSeconds(const std::string& stage) const;
};

// A failure or retry reason with what varies between episodes taken out (service addresses, numbers, subtask
// ids), so that equal causes group together in the report: `coordinator (127.0.0.1:4551): subtask s5: arm
// cannot reach pre-place pose left (0.396, -0.269, 0.143) m` → `coordinator: subtask s#: arm cannot reach
// pre-place pose left (#, #, #) m`. At most 160 characters.
std::string ReasonCategory(const std::string& reason);

// Reason lists are written as distinct values, each at most kMaxReasonChars long, and reals are rounded to
// six decimals, to keep episodes.jsonl small.
inline constexpr size_t kMaxReasonChars = 300;
nlohmann::json EpisodeRecordToJson(const EpisodeRecord& record);
absl::StatusOr<EpisodeRecord> EpisodeRecordFromJson(const nlohmann::json& json);

// Parses episodes.jsonl text (one JSON object per non-empty line). INVALID_ARGUMENT names the line.
absl::StatusOr<std::vector<EpisodeRecord>> ParseEpisodeLines(const std::string& text);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_EPISODE_RECORD_H_
