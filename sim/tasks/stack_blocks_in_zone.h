// Family (a) "stack-blocks-in-zone" (LoHoRavens StackAllBlocksOnAZone): 3-5 blocks of 4 cm with distinct
// colours and one 0.12 m zone of another colour; "stack all the blocks on the green zone". Ground truth: a
// chain s1 (first block into the zone) -> s2 (next block on the first) -> ...; reward: kStack goal (xy inside
// the zone, bottom at k * 4 cm within 1.5 cm, contiguous from the zone floor, any order). Max rounds N + 2.
// Colours come from the split's palette (CLIPort's quirk of always using TRAIN here is not reproduced).
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate.
#ifndef EXS2D_SIM_TASKS_STACK_BLOCKS_IN_ZONE_H_
#define EXS2D_SIM_TASKS_STACK_BLOCKS_IN_ZONE_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class StackBlocksInZone final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "stack-blocks-in-zone";
  static constexpr double kZoneSizeM = 0.12;
  static constexpr double kZTolerance = 0.015;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_STACK_BLOCKS_IN_ZONE_H_
