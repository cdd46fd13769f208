#include "sim/tasks/task_registry.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "sim/tasks/assemble_kit.h"
#include "sim/tasks/blocks_in_bowls.h"
#include "sim/tasks/stack_blocks_in_zone.h"
#include "sim/tasks/symmetric_letters.h"

namespace exs2d::sim::tasks {

std::vector<std::string> TaskFamilyNames() {
  return {std::string(StackBlocksInZone::kName), std::string(BlocksInBowls::kName),
          std::string(SymmetricLetters::kName), std::string(AssembleKit::kName)};
}

absl::StatusOr<std::unique_ptr<TaskFamily>> CreateTaskFamily(absl::string_view name) {
  if (name == StackBlocksInZone::kName) return std::make_unique<StackBlocksInZone>();
  if (name == BlocksInBowls::kName) return std::make_unique<BlocksInBowls>();
  if (name == SymmetricLetters::kName) return std::make_unique<SymmetricLetters>();
  if (name == AssembleKit::kName) return std::make_unique<AssembleKit>();
  return absl::NotFoundError(
      absl::StrCat("unknown task family \"", name, "\"; known: ", absl::StrJoin(TaskFamilyNames(), ", ")));
}

}  // namespace exs2d::sim::tasks
