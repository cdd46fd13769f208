// Records single-arm demonstrations from the simulated cell into an exs2d-demos dataset (common/demos): for
// each (family, seed) episode it builds the cell's sim backend as the arm gateway does (MakeCellBackends with
// backend "sim" and the cell file), resets it to the episode (GatewaySimBackend::ResetEpisode) and, for each
// ground-truth subtask in order, captures the camera through the backend and converts the frame as the
// gateway serves it to the orchestrator (arm_gateway ToProto with RAW_RGB8 + RAW_DEPTH_F32, then
// observation::Decode: lossless), takes the oracle's closed-loop pick and place (sim/tasks/oracle.h
// OracleActionFor on the current poses), carries it out with the scripted demonstrator
// (oracle_demonstrator.h) and re-evaluates the reward (GatewaySimBackend::Evaluate). One Capture per step and
// nothing else is rendered.
//
// An episode whose final reward is below tasks::kSuccessReward (0.99) is skipped (not written) and counted;
// seeds seed_start, seed_start + 1, ... are tried until `demos_per_family` episodes are recorded or
// `max_attempts_per_family` seeds were tried. With jobs > 1 episodes run in parallel worlds; the dataset is
// written in seed order and is byte-identical whatever the job count (each episode depends only on its seed);
// no more episodes are in flight than are still needed, so with no skips nothing is recorded in vain.
//
// Status codes: INVALID_ARGUMENT naming the option (unknown family, demos < 1, jobs outside 1..16, the eval
// split without allow_eval_split); the cell file's and the sim's errors at Create; the writer's errors;
// INTERNAL when the backend's episode and the regenerated one disagree. Thread-safety: Record is called from
// one thread.
#ifndef EXS2D_TOOLS_DEMOS_DEMO_RECORDER_H_
#define EXS2D_TOOLS_DEMOS_DEMO_RECORDER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/demos/demo_types.h"
#include "common/demos/demo_writer.h"

namespace exs2d::demos {

struct RecorderOptions {
  std::string cell_file = "deploy/cells/sim_default.yaml";
  std::vector<std::string> families;  // Registry names (sim/tasks/task_registry.h).
  int demos_per_family = 1;
  uint64_t seed_start = 1;
  std::string split = "train";
  bool allow_eval_split = false;
  int jobs = 1;                       // Parallel simulated worlds.
  int max_attempts_per_family = 0;    // 0: demos + max(demos, 10).
  double camera_noise_color = 0.0;    // As the gateway's sim.camera_noise_color (default 0).
  double camera_noise_depth_m = 0.0;  // As sim.camera_noise_depth_m.
};

// One episode as recorded, before it is written.
struct RecordedEpisode {
  EpisodeHeader header;
  std::vector<DemoStep> steps;
  double final_reward = 0.0;
  bool success = false;
  int relayed_steps = 0;  // Subtasks the demonstrator handed over between the arms.
  std::string problems;   // The demonstrator's notes (empty when every action was clean).
  double wall_s = 0.0;
  double capture_s = 0.0;       // Of wall_s: Capture + conversion + ground truth + reward before.
  double demonstrator_s = 0.0;  // Of wall_s: planning and physics of the subtasks.
};

struct FamilyReport {
  std::string family;
  int recorded = 0;
  int skipped = 0;
  std::vector<uint64_t> skipped_seeds;
  uint64_t first_seed = 0;
  uint64_t last_seed = 0;  // Last seed written or skipped.
  int64_t steps = 0;
  double wall_s = 0.0;          // Recording and writing this family.
  double cpu_s = 0.0;           // Process CPU time over that span (all threads, renderer included).
  double episode_wall_s = 0.0;  // Sum of the recorded episodes' own times (one world each), and its parts:
  double capture_s = 0.0;
  double demonstrator_s = 0.0;
  double write_s = 0.0;  // PNG encoding and writing, in this thread.
};

struct RecordReport {
  std::vector<FamilyReport> families;
  double wall_s = 0.0;
};

class DemoRecorder final {
 public:
  // Loads the cell, builds `jobs` simulated worlds. Nothing is recorded yet.
  static absl::StatusOr<std::unique_ptr<DemoRecorder>> Create(const RecorderOptions& options);
  ~DemoRecorder();

  // The DatasetInfo a writer for this recording should be created with.
  DatasetInfo MakeDatasetInfo(const std::string& created_by) const;

  // Records every family into `writer` (which the caller closes). `progress` gets one line per episode.
  absl::StatusOr<RecordReport> Record(DemoWriter& writer,
                                      const std::function<void(const std::string&)>& progress);

  // One episode in world 0, not written (for tests and tools).
  absl::StatusOr<RecordedEpisode> RecordEpisode(const std::string& family, uint64_t seed);

 private:
  struct Impl;
  explicit DemoRecorder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace exs2d::demos

#endif  // EXS2D_TOOLS_DEMOS_DEMO_RECORDER_H_
