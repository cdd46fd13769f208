#include "services/subtask_generator/eval/token_accuracy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::subtask {
namespace {

using ::testing::ElementsAre;

domain::Subtask Make(std::string id, std::string text, std::string pick, std::string target,
                     std::vector<std::string> predecessors = {}) {
  domain::Subtask subtask;
  subtask.id = std::move(id);
  subtask.text = std::move(text);
  subtask.pick.object_id = std::move(pick);
  subtask.target.object_id = std::move(target);
  subtask.predecessors = std::move(predecessors);
  return subtask;
}

TEST(TokenAccuracyTest, TokensAreLowerCaseWords) {
  EXPECT_THAT(TextTokens("Put the RED block, in the bowl."), ElementsAre("put", "the", "red", "block", "in", "the", "bowl"));
}

TEST(TokenAccuracyTest, IndependentSubtasksCompareInAnyOrder) {
  const std::vector<domain::Subtask> truth = {Make("s1", "put the red block in the red bowl", "r", "R"),
                                              Make("s2", "put the blue block in the blue bowl", "b", "B")};
  const std::vector<domain::Subtask> generated = {Make("a", "put the blue block in the blue bowl", "b", "B"),
                                                  Make("b", "put the red block in the red bowl", "r", "R")};
  const PlanComparison comparison = ComparePlans(generated, truth);
  EXPECT_EQ(comparison.edits, 0);
  EXPECT_EQ(comparison.truth_tokens, 17);  // 8 + separator + 8.
  EXPECT_DOUBLE_EQ(comparison.token_accuracy, 1.0);
  EXPECT_TRUE(comparison.placements_exact);
  EXPECT_TRUE(comparison.precedence_exact);
}

TEST(TokenAccuracyTest, ChainOrderCounts) {
  const std::vector<domain::Subtask> truth = {Make("s1", "put the red block on the green zone", "r", "z"),
                                              Make("s2", "put the blue block on the red block", "b", "r", {"s1"})};
  const std::vector<domain::Subtask> swapped = {Make("s1", "put the blue block on the green zone", "b", "z"),
                                                Make("s2", "put the red block on the blue block", "r", "b", {"s1"})};
  const PlanComparison comparison = ComparePlans(swapped, truth);
  EXPECT_EQ(comparison.edits, 3);  // blue/red, red/blue, red/blue.
  EXPECT_NEAR(comparison.token_accuracy, 1.0 - 3.0 / 17.0, 1e-12);
  EXPECT_FALSE(comparison.placements_exact);
  EXPECT_FALSE(comparison.precedence_exact);
}

TEST(TokenAccuracyTest, MissingPlanScoresZeroAndEditDistanceIsLevenshtein) {
  const std::vector<domain::Subtask> truth = {Make("s1", "put the red block on the green zone", "r", "z")};
  EXPECT_DOUBLE_EQ(ComparePlans({}, truth).token_accuracy, 0.0);
  EXPECT_EQ(EditDistance({"a", "b", "c"}, {"a", "c"}), 1);
  EXPECT_EQ(EditDistance({}, {"a", "c"}), 2);
  EXPECT_EQ(EditDistance({"x", "y"}, {"y", "x"}), 2);
}

}  // namespace
}  // namespace exs2d::subtask
