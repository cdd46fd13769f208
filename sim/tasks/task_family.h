// A benchmark task family (docs/architecture.md §5): generates seeded episodes (scene, instruction, ground-truth subtask
// DAG, goals) and scores final object poses. One final class per family, created by name through
// task_registry.h: "stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters", "assemble-kit".
//
// Generation is deterministic: the same (seed, split, workspace) gives the same episode on any platform.
// Units and frames: episode.h. Thread-safety: implementations are stateless; every method is const and safe
// to call from several threads.
#ifndef EXS2D_SIM_TASKS_TASK_FAMILY_H_
#define EXS2D_SIM_TASKS_TASK_FAMILY_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/episode_evaluator.h"

namespace exs2d::sim::tasks {

struct GenerateOptions {
  uint64_t seed = 0;
  Split split = Split::kTrain;
  Workspace workspace = kDefaultCellWorkspace;  // Callers on a cell pass cell::BoundsOf(its workspace).
};

class TaskFamily {
 public:
  virtual ~TaskFamily() = default;

  // Registry name.
  virtual absl::string_view name() const = 0;

  // INVALID_ARGUMENT naming the field for a bad workspace, or when the workspace cannot hold even the
  // family's smallest scene (counts are reduced first, down to the family minimum, with a note).
  virtual absl::StatusOr<Episode> Generate(const GenerateOptions& options) const = 0;

  // EvaluateEpisode after checking that the episode belongs to this family (INVALID_ARGUMENT otherwise).
  absl::StatusOr<EpisodeEvaluation> Evaluate(const Episode& episode, const ObjectPoseMap& final_poses) const;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_TASK_FAMILY_H_
