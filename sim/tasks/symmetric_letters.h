// Family (c) "symmetric-letters" (the paper's "finding horizontal symmetry letters"; no Ravens original): 4-6
// letter pieces from the split's letter set (letter_table.h), 1-3 of them with a horizontal (top-bottom
// mirror) axis of symmetry and the rest without, random yaw, and one 0.15 m zone. "put the letters with a
// horizontal axis of symmetry in the blue zone". No precedence; reward: kZone goal, symmetric letters in,
// the others out (a wrong letter in the zone costs what a right one earns). Max rounds n_targets + 2.
// The zone is 0.15 m (LoHoRavens' larger zone size) so that three letters fit in it side by side: the
// ground-truth targets are the 4 cells of a 2 x 2 grid of 0.075 m in the zone, each holding a letter at
// any yaw.
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate.
#ifndef EXS2D_SIM_TASKS_SYMMETRIC_LETTERS_H_
#define EXS2D_SIM_TASKS_SYMMETRIC_LETTERS_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class SymmetricLetters final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "symmetric-letters";
  static constexpr double kZoneSizeM = 0.15;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_SYMMETRIC_LETTERS_H_
