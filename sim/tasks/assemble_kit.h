// Family (d) "assemble-kit" (CLIPort assembling-kits-seq): a fixed 0.28 x 0.20 x 0.005 m kit at a random
// pose with 5 holes (1 mm visual-only markings at Ravens' kit-frame positions, each at its own random yaw)
// and 5 pieces of distinct colours whose shapes are drawn with replacement from the split's kit shapes
// (kit_shape_table.h; at most 3 of a kind). "assemble the kit" or one "put the red E in the left E hole"
// clause per piece. Holes of a repeated shape are told apart by "left/right/middle" (world +y is left, as
// seen by the arms facing +x) or "top/bottom/middle" (+x is top, far from the arms), along the axis where the
// duplicates spread most. No precedence; reward: kPose goal, 1 cm and 15 deg modulo the piece's rotational
// symmetry, any hole of the piece's shape, one piece per hole. Max rounds 5 + 2.
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate.
#ifndef EXS2D_SIM_TASKS_ASSEMBLE_KIT_H_
#define EXS2D_SIM_TASKS_ASSEMBLE_KIT_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class AssembleKit final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "assemble-kit";
  static constexpr int kPieceCount = 5;
  static constexpr double kPosTolerance = 0.01;
  static constexpr double kYawToleranceRad = 15.0 * M_PI / 180.0;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_ASSEMBLE_KIT_H_
