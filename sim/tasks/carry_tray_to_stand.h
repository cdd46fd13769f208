// Family (h') "carry-tray-to-stand": the nearest rigid-body stand-in for the paper's real-world task h
// (towel folding, two corner folds at the same time) that needs both arms at once. A tray (0.34 m, a handle
// block at each end) lies on the table along world y with a 4 cm block on it; a stand of two pedestals
// stands farther out. Both handles must be lifted together and set on the stand: the two subtasks ("put the
// left handle of the blue tray on the gray stand", and the right one) share simultaneity_group "carry_tray"
// and run in one round, one per arm. Suction pivots on the tray (TaskObject::suction_pivots), so physics
// decides what one arm alone does: the tray hangs from the one cup, its far end drags on the table (the
// tray may still be dragged onto the stand), and the tilt slides the block out of the tray's middle.
// Reward: kCarry (episode.h): 1/2 per handle on its pedestal, halved unless the block is still within 4 cm
// of the tray's centre (it slides from 8.5 degrees of tilt), so one arm alone earns at most 1/2.
// Max rounds 4 (the subtasks + 2).
//
// The cloth of task h itself is family fold-cloth (fold_cloth.h); this is its rigid-body counterpart.
// Layout: the tray at 8.5 cm (+-1 cm) from the workspace's near edge, the stand at 8.5 cm (+-1 cm) from its
// far edge, both within 4 cm of y = 0 (the band both arms reach) and turned by at most 0.15 rad from world y.
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate (INVALID_ARGUMENT when
// the workspace is too shallow for the tray and the stand side by side).
#ifndef EXS2D_SIM_TASKS_CARRY_TRAY_TO_STAND_H_
#define EXS2D_SIM_TASKS_CARRY_TRAY_TO_STAND_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class CarryTrayToStand final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "carry-tray-to-stand";
  static constexpr absl::string_view kGroup = "carry_tray";
  static constexpr double kEndPosTolerance = 0.02;
  static constexpr double kEndHeightTolerance = 0.01;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_CARRY_TRAY_TO_STAND_H_
