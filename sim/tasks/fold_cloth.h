// Family (h) "fold-cloth": the paper's real-world task h (towel folding, two corner folds at the same time)
// in simulation. A square cloth (object_factory.h's MakeCloth: 9 x 9 nodes, 0.22 m between its corner nodes)
// in one of the split's colours but brown (the kit's) lies flat on the table, its edges within 0.1 rad of the
// world axes. Its two near corners (the arm side,
// low world x) must be laid onto its two far corners at the same time: the two subtasks ("fold the near left
// corner of the orange cloth onto its far left corner", and the right one) share simultaneity_group
// "fold_cloth" and run in one round, one per arm. Left is +y in the world.
// Reward: kFold (episode.h): per corner pair, half of clamp((0.22 - d) / (0.22 - 0.02), 0, 1) at distance d
// between the corner nodes' centres; an unfolded cloth earns 0, both corners within 2 cm earn 1.
// Max rounds 4 (the subtasks + 2).
//
// Layout: the cloth's centre 19.5 cm (+-5 mm) beyond the workspace's near edge, within 3 cm of y = 0 (the
// band both arms reach), turned by at most 0.1 rad.
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate (INVALID_ARGUMENT when
// the workspace cannot hold the cloth).
#ifndef EXS2D_SIM_TASKS_FOLD_CLOTH_H_
#define EXS2D_SIM_TASKS_FOLD_CLOTH_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class FoldCloth final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "fold-cloth";
  static constexpr absl::string_view kGroup = "fold_cloth";
  static constexpr double kCornerTolerance = 0.02;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_FOLD_CLOTH_H_
