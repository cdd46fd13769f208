#include "common/domain/subtask.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::domain {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

Subtask Make(std::string id, std::vector<std::string> predecessors = {}) {
  Subtask subtask;
  subtask.id = std::move(id);
  subtask.predecessors = std::move(predecessors);
  return subtask;
}

TEST(ComputeLevelsTest, ChainGivesOneSubtaskPerLevel) {
  auto levels = ComputeLevels({Make("a"), Make("b", {"a"}), Make("c", {"b"})});
  ASSERT_TRUE(levels.ok()) << levels.status();
  EXPECT_THAT(*levels, ElementsAre(ElementsAre("a"), ElementsAre("b"), ElementsAre("c")));
}

TEST(ComputeLevelsTest, DiamondKeepsInputOrderWithinALevel) {
  auto levels = ComputeLevels({Make("d", {"b", "c"}), Make("c", {"a"}), Make("b", {"a"}), Make("a")});
  ASSERT_TRUE(levels.ok()) << levels.status();
  EXPECT_THAT(*levels, ElementsAre(ElementsAre("a"), ElementsAre("c", "b"), ElementsAre("d")));
}

TEST(ComputeLevelsTest, IndependentSubtasksShareTheFirstLevel) {
  auto levels = ComputeLevels({Make("x"), Make("y"), Make("z")});
  ASSERT_TRUE(levels.ok());
  EXPECT_THAT(*levels, ElementsAre(ElementsAre("x", "y", "z")));
}

TEST(ComputeLevelsTest, CycleIsInvalidArgumentListingTheSubtasksInIt) {
  auto levels = ComputeLevels({Make("a"), Make("b", {"c"}), Make("c", {"b"})});
  ASSERT_EQ(levels.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(levels.status().message(), HasSubstr("cycle among subtasks b, c"));
}

TEST(ComputeLevelsTest, UnknownPredecessorAndDuplicateIdAreBothReported) {
  auto status = ValidateSubtaskDag({Make("a"), Make("a"), Make("b", {"ghost"})});
  ASSERT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("duplicate subtask id \"a\""));
  EXPECT_THAT(status.message(), HasSubstr("unknown predecessor \"ghost\""));
}

TEST(ComputeLevelsTest, SelfLoopIsRejected) {
  auto status = ValidateSubtaskDag({Make("a", {"a"})});
  EXPECT_THAT(status.message(), HasSubstr("its own predecessor"));
}

TEST(ComputeLevelsTest, EmptyPlanHasNoLevels) {
  auto levels = ComputeLevels({});
  ASSERT_TRUE(levels.ok());
  EXPECT_TRUE(levels->empty());
}

TEST(WithoutSubtasksAndDependentsTest, DropsTheGivenUpSubtasksAndEverythingBehindThemOnly) {
  // a -> b -> c, d -> c, e alone: giving up a removes a, b and c (c waits on b), keeps d and e.
  const std::vector<Subtask> plan = {Make("a"), Make("b", {"a"}), Make("c", {"b", "d"}), Make("d"),
                                     Make("e")};
  std::vector<std::string> kept;
  for (const Subtask& s : WithoutSubtasksAndDependents(plan, {"a"})) kept.push_back(s.id);
  EXPECT_EQ(kept, (std::vector<std::string>{"d", "e"}));
  kept.clear();
  for (const Subtask& s : WithoutSubtasksAndDependents(plan, {"d", "ghost"})) kept.push_back(s.id);
  EXPECT_EQ(kept, (std::vector<std::string>{"a", "b", "e"}));
  EXPECT_EQ(WithoutSubtasksAndDependents(plan, {}).size(), plan.size());
}

TEST(CategoryTest, NamesRoundTripAndUnknownNameIsRejected) {
  for (ObjectCategory category : {ObjectCategory::kBlock, ObjectCategory::kBowl, ObjectCategory::kZone,
                                  ObjectCategory::kLetter, ObjectCategory::kKit, ObjectCategory::kKitHole,
                                  ObjectCategory::kKitPiece}) {
    auto parsed = ParseCategory(CategoryName(category));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, category);
  }
  EXPECT_EQ(ParseCategory("spoon").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::domain
