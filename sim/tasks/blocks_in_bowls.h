// Family (b) "blocks-in-bowls" (LoHoRavens PutBlockInMatchingBowl): 5-7 fixed bowls of distinct colours,
// 5..n_bowls blocks colour-matched to the first bowls, and 0-6 distractors (a block or a bowl each, in
// colours no target uses, so each split's 7 colours bound the scene: with 7 bowls there is no colour left
// for a distractor). "put the blocks in the bowls with matching colors". No precedence; reward: kPose goal,
// 5 cm, yaw ignored, one block per bowl. Max rounds n_blocks + 2.
// Bowls, including distractor bowls, are fixed (CLIPort makes distractor bowls movable; here nothing is
// asked of them, so they are fixed like every bowl). If a layout fails, distractors are dropped first, then
// bowls without a block, then block-bowl pairs down to 5 (a note says so).
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate.
#ifndef EXS2D_SIM_TASKS_BLOCKS_IN_BOWLS_H_
#define EXS2D_SIM_TASKS_BLOCKS_IN_BOWLS_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class BlocksInBowls final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "blocks-in-bowls";
  static constexpr double kPosTolerance = 0.05;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_BLOCKS_IN_BOWLS_H_
