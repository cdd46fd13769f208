#include "sim/tasks/task_registry.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "sim/tasks/assemble_kit.h"
#include "sim/tasks/blocks_in_bowls.h"
#include "sim/tasks/carry_tray_to_stand.h"
#include "sim/tasks/fold_cloth.h"
#include "sim/tasks/roll_in_bowl_then_lid.h"
#include "sim/tasks/stack_blocks_in_zone.h"
#include "sim/tasks/symmetric_letters.h"

namespace exs2d::sim::tasks {

std::vector<std::string> TaskFamilyNames() {
  return {std::string(StackBlocksInZone::kName), std::string(BlocksInBowls::kName),
          std::string(SymmetricLetters::kName), std::string(AssembleKit::kName)};
}

std::vector<std::string> TwoArmTaskFamilyNames() {
  return {std::string(RollInBowlThenLid::kName), std::string(CarryTrayToStand::kName),
          std::string(FoldCloth::kName)};
}

std::vector<std::string> AllTaskFamilyNames() {
  std::vector<std::string> names = TaskFamilyNames();
  for (std::string& name : TwoArmTaskFamilyNames()) names.push_back(std::move(name));
  return names;
}

absl::StatusOr<std::unique_ptr<TaskFamily>> CreateTaskFamily(absl::string_view name) {
  if (name == StackBlocksInZone::kName) return std::make_unique<StackBlocksInZone>();
  if (name == BlocksInBowls::kName) return std::make_unique<BlocksInBowls>();
  if (name == SymmetricLetters::kName) return std::make_unique<SymmetricLetters>();
  if (name == AssembleKit::kName) return std::make_unique<AssembleKit>();
  if (name == RollInBowlThenLid::kName) return std::make_unique<RollInBowlThenLid>();
  if (name == CarryTrayToStand::kName) return std::make_unique<CarryTrayToStand>();
  if (name == FoldCloth::kName) return std::make_unique<FoldCloth>();
  return absl::NotFoundError(
      absl::StrCat("unknown task family \"", name, "\"; known: ", absl::StrJoin(AllTaskFamilyNames(), ", ")));
}

absl::StatusOr<Episode> GenerateEpisode(absl::string_view family, const GenerateOptions& options) {
  absl::StatusOr<std::unique_ptr<TaskFamily>> generator = CreateTaskFamily(family);
  if (!generator.ok()) return generator.status();
  return (*generator)->Generate(options);
}

}  // namespace exs2d::sim::tasks
