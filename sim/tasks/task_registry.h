// Task families by name, as the sim backend's config and the benchmarks name them.
//
// Errors: NOT_FOUND for an unknown name (the message lists the known ones). Thread-safety: safe from any
// thread; the returned families are stateless.
#ifndef EXS2D_SIM_TASKS_TASK_REGISTRY_H_
#define EXS2D_SIM_TASKS_TASK_REGISTRY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

// "stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters", "assemble-kit" (docs/architecture.md §5
// order). The four Ravens-derived benchmark families of Table I, which one arm can do alone. Consumers that
// train or score on the Table I set (demonstrations, the learned agent, grounding benches) iterate these.
std::vector<std::string> TaskFamilyNames();

// The paper's real-world tasks g and h in simulation (issue 16): families whose DAG carries an order between
// subtasks of one set ("roll-in-bowl-then-lid") or needs both arms at once ("carry-tray-to-stand",
// "fold-cloth").
std::vector<std::string> TwoArmTaskFamilyNames();

// TaskFamilyNames() followed by TwoArmTaskFamilyNames(): every name CreateTaskFamily accepts.
std::vector<std::string> AllTaskFamilyNames();

absl::StatusOr<std::unique_ptr<TaskFamily>> CreateTaskFamily(absl::string_view name);

// The one way an episode is made: the family by name, then its Generate (the sim world's reset, the demo
// recorder, the coordinator's family-scene tests, the benchmark's bounds and the evaluation sets all call
// this, so one (family, seed, split, workspace) is one episode everywhere). NOT_FOUND for an unknown family;
// the family's INVALID_ARGUMENT for bad options.
absl::StatusOr<Episode> GenerateEpisode(absl::string_view family, const GenerateOptions& options);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_TASK_REGISTRY_H_
