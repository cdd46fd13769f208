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
  // A group runs whole or not at all: giving up g1 removes its partner g2 and what waits on g2.
  std::vector<Subtask> grouped = {Make("g1"), Make("g2"), Make("x", {"g2"}), Make("y")};
  grouped[0].simultaneity_group = grouped[1].simultaneity_group = "fold";
  kept.clear();
  for (const Subtask& s : WithoutSubtasksAndDependents(grouped, {"g1"})) kept.push_back(s.id);
  EXPECT_EQ(kept, (std::vector<std::string>{"y"}));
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

Subtask Grouped(std::string id, std::string group, std::vector<std::string> predecessors = {}) {
  Subtask subtask = Make(std::move(id), std::move(predecessors));
  subtask.simultaneity_group = std::move(group);
  return subtask;
}

TEST(SimultaneityGroupTest, MembersShareTheLevelOfTheLaterOne) {
  // b waits for a; its partner c is ready at once but must start with b.
  auto levels =
      ComputeLevels({Make("a"), Grouped("b", "fold", {"a"}), Grouped("c", "fold"), Make("d", {"c"})});
  ASSERT_TRUE(levels.ok()) << levels.status();
  EXPECT_THAT(*levels, ElementsAre(ElementsAre("a"), ElementsAre("b", "c"), ElementsAre("d")));
}

TEST(SimultaneityGroupTest, GroupOfOneIsInvalidArgumentNamingTheFieldAndTheId) {
  auto status = ValidateSubtaskDag({Make("a"), Grouped("b", "fold")});
  ASSERT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("subtasks[1].simultaneity_group: group \"fold\" has 1 member (b)"));
}

TEST(SimultaneityGroupTest, GroupLargerThanTheArmsIsInvalidArgument) {
  auto status = ValidateSubtaskDag({Grouped("a", "g"), Grouped("b", "g"), Grouped("c", "g")});
  ASSERT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              HasSubstr("subtasks[0].simultaneity_group: group \"g\" has 3 members (a, b, c)"));
  EXPECT_THAT(status.message(), HasSubstr("more than the 2 arms"));
}

TEST(SimultaneityGroupTest, MemberDependingOnItsPartnerIsInvalidArgumentDirectlyOrTransitively) {
  auto direct = ValidateSubtaskDag({Grouped("a", "g"), Grouped("b", "g", {"a"})});
  ASSERT_EQ(direct.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(direct.message(),
              HasSubstr("subtasks[1].simultaneity_group: \"b\" depends directly on \"a\" of the same "
                        "simultaneity group \"g\""));
  auto transitive = ValidateSubtaskDag({Grouped("a", "g"), Make("m", {"a"}), Grouped("b", "g", {"m"})});
  ASSERT_EQ(transitive.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(transitive.message(), HasSubstr("\"b\" depends transitively on \"a\""));
}

TEST(SimultaneityGroupTest, GroupsWaitingOnEachOtherInACircleAreInvalidArgument) {
  // c after a, b after d: group {a, b} must precede group {c, d} and follow it.
  auto status = ValidateSubtaskDag(
      {Grouped("a", "g1"), Grouped("b", "g1", {"d"}), Grouped("c", "g2", {"a"}), Grouped("d", "g2")});
  ASSERT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("simultaneity groups can never be scheduled"));
  EXPECT_THAT(status.message(), HasSubstr("a, b, c, d"));
}

TEST(SimultaneityGroupTest, GroupsAreListedInInputOrder) {
  auto groups = SimultaneityGroups({Grouped("x", "z"), Make("y"), Grouped("w", "a"), Grouped("v", "z")});
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].first, "z");
  EXPECT_THAT(groups[0].second, ElementsAre("x", "v"));
  EXPECT_EQ(groups[1].first, "a");
  EXPECT_THAT(groups[1].second, ElementsAre("w"));
}

}  // namespace
}  // namespace exs2d::domain
