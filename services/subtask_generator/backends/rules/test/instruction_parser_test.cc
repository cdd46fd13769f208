#include "services/subtask_generator/backends/rules/instruction_parser.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::subtask {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

ParsedInstruction Parse(absl::string_view text) {
  InstructionParser parser{RulesBackendConfig{}};
  auto parsed = parser.Parse(text);
  EXPECT_TRUE(parsed.ok()) << text << ": " << parsed.status();
  return parsed.ok() ? *parsed : ParsedInstruction{};
}

TEST(InstructionParserTest, KitPieceAndHoleWithLocation) {
  const ParsedInstruction parsed = Parse("put the red E in the left E hole");
  EXPECT_EQ(parsed.intent, Intent::kPlace);
  EXPECT_EQ(parsed.pick.color, "red");
  EXPECT_EQ(parsed.pick.label, "E");
  EXPECT_EQ(parsed.target.label, "E");
  EXPECT_THAT(parsed.target.locations, ElementsAre("left"));
  EXPECT_TRUE(parsed.target.categories.count(domain::ObjectCategory::kKitHole));
}

TEST(InstructionParserTest, LetterAIsALabelNotAnArticle) {
  const ParsedInstruction parsed = Parse("put the A in the A hole");
  EXPECT_EQ(parsed.pick.label, "A");
  EXPECT_EQ(parsed.target.label, "A");
  EXPECT_EQ(Parse("put a red block in a blue bowl").pick.label, "");
}

TEST(InstructionParserTest, PickUpAndPlacePhrasing) {
  const ParsedInstruction parsed = Parse("pick up the blue block and put it in the yellow bowl");
  EXPECT_EQ(parsed.pick.color, "blue");
  EXPECT_EQ(parsed.target.color, "yellow");
  EXPECT_TRUE(parsed.target.categories.count(domain::ObjectCategory::kBowl));
}

TEST(InstructionParserTest, QuantitiesAndColourRelation) {
  ParsedInstruction parsed = Parse("put the red blocks in a blue bowl");
  EXPECT_EQ(parsed.pick.quantity, Quantity::kAll);
  EXPECT_EQ(parsed.target.quantity, Quantity::kAny);
  EXPECT_EQ(parsed.color_relation, ColorRelation::kNone);
  parsed = Parse("place every block into the bowl of the same colour");
  EXPECT_EQ(parsed.pick.quantity, Quantity::kAll);
  EXPECT_EQ(parsed.color_relation, ColorRelation::kSame);
  EXPECT_EQ(parsed.target.color, "");
}

TEST(InstructionParserTest, StackAndAssembleIntents) {
  EXPECT_EQ(Parse("stack all the blocks on the green zone").intent, Intent::kStack);
  EXPECT_EQ(Parse("assemble the kit").intent, Intent::kAssembleKit);
  const ParsedInstruction parsed = Parse("put the letters that are not symmetric top to bottom in the blue zone");
  EXPECT_EQ(parsed.symmetry, SymmetryAxis::kHorizontal);
  EXPECT_TRUE(parsed.symmetry_negated);
}

TEST(InstructionParserTest, NotUnderstood) {
  InstructionParser parser{RulesBackendConfig{}};
  EXPECT_THAT(parser.Parse("dance").status().message(), HasSubstr("not understood"));
  EXPECT_THAT(parser.Parse("").status().message(), HasSubstr("empty"));
  EXPECT_EQ(parser.Parse("put the block").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(InstructionParserTest, SequenceGroupsAndOrderingModifiers) {
  InstructionParser parser{RulesBackendConfig{}};
  auto items = parser.ParseAll("first put the red block in the red bowl, then the blue block in the blue bowl");
  ASSERT_TRUE(items.ok()) << items.status();
  ASSERT_EQ(items->size(), 2u);
  EXPECT_EQ((*items)[0].sequence_group, 0);
  EXPECT_EQ((*items)[1].sequence_group, 1);
  items = parser.ParseAll("put the red block in the red bowl and the blue block in the blue bowl");
  ASSERT_TRUE(items.ok()) << items.status();
  ASSERT_EQ(items->size(), 2u);
  EXPECT_EQ((*items)[1].sequence_group, 0);
  const ParsedInstruction parsed = Parse("place the blocks in the matching bowls, starting with the red one");
  ASSERT_EQ(parsed.starting_with.size(), 1u);
  EXPECT_EQ(parsed.starting_with[0].color, "red");
  EXPECT_TRUE(Parse("put the blocks in the bowls of the same colour one at a time").one_at_a_time);
}

TEST(InstructionParserTest, QuantitiesExceptionsRelationsAndCoordination) {
  EXPECT_EQ(Parse("put two of the blocks in the green zone").pick.count, 2);
  EXPECT_EQ(Parse("put all but one of the blocks in the green zone").pick.leave_out, 1);
  ParsedInstruction parsed = Parse("put the blocks except the red one in the green zone");
  ASSERT_EQ(parsed.pick.excluded.size(), 1u);
  EXPECT_EQ(parsed.pick.excluded[0].color, "red");
  parsed = Parse("put the block next to the red bowl in the green zone");
  EXPECT_EQ(parsed.pick.relation, Relation::kNextTo);
  ASSERT_EQ(parsed.pick.reference.size(), 1u);
  EXPECT_EQ(parsed.pick.reference[0].color, "red");
  EXPECT_TRUE(parsed.target.categories.count(domain::ObjectCategory::kZone));
  parsed = Parse("put the red and blue blocks in the green zone");
  EXPECT_EQ(parsed.pick.color, "red");
  ASSERT_EQ(parsed.pick.alternatives.size(), 1u);
  EXPECT_EQ(parsed.pick.alternatives[0].color, "blue");
  EXPECT_EQ(Parse("move the letters that look the same upside down into the blue zone").symmetry,
            SymmetryAxis::kHalfTurn);
}

TEST(InstructionParserTest, AWordNotUnderstoodIsNamed) {
  InstructionParser parser{RulesBackendConfig{}};
  const auto parsed = parser.Parse("put the heavy block in the green zone");
  EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(parsed.status().message(), HasSubstr("the word \"heavy\" is not understood"));
}

}  // namespace
}  // namespace exs2d::subtask

namespace exs2d::subtask {
namespace {

TEST(RulesBackendConfigTest, EnumNamesRoundTrip) {
  for (StackOrder order : {StackOrder::kLargestFirst, StackOrder::kNearestFirst, StackOrder::kFarthestFirst,
                           StackOrder::kSceneOrder}) {
    EXPECT_EQ(*ParseStackOrder(StackOrderName(order)), order);
  }
  EXPECT_EQ(*ParseTargetChoice("nearest"), TargetChoice::kNearest);
  EXPECT_EQ(ParseStackOrder("tallest").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseTargetChoice("random").status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::subtask
