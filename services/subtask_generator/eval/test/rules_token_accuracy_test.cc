// The rules backend against the task families' ground truth: every family, both splits, on a sample of
// seeds (the full 400-episode figure comes from exs2d_subtask_token_accuracy_bench).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"
#include "services/subtask_generator/backends/backend_factory.h"
#include "services/subtask_generator/eval/token_accuracy.h"

namespace exs2d::subtask {
namespace {

namespace tasks = ::exs2d::sim::tasks;

class RulesTokenAccuracyTest : public ::testing::TestWithParam<std::tuple<std::string, tasks::Split>> {};

TEST_P(RulesTokenAccuracyTest, MatchesTheGroundTruthDag) {
  const auto& [family_name, split] = GetParam();
  auto family = tasks::CreateTaskFamily(family_name);
  ASSERT_TRUE(family.ok()) << family.status();
  auto backend = CreateSubtaskBackend(SubtaskGeneratorConfig{});
  ASSERT_TRUE(backend.ok()) << backend.status();
  long edits = 0;
  long truth_tokens = 0;
  for (uint64_t seed = 1; seed <= 40; seed += 2) {
    tasks::GenerateOptions options;
    options.seed = seed;
    options.split = split;
    auto episode = (*family)->Generate(options);
    ASSERT_TRUE(episode.ok()) << episode.status();
    auto plan = (*backend)->GenerateSubtasks(EncodedImage{}, tasks::DescribeScene(*episode), episode->instruction,
                                             absl::InfiniteFuture());
    ASSERT_TRUE(plan.ok()) << "seed " << seed << " \"" << episode->instruction << "\": " << plan.status();
    const PlanComparison comparison = ComparePlans(plan->subtasks, episode->subtasks);
    EXPECT_TRUE(comparison.precedence_exact) << "seed " << seed << ": " << episode->instruction;
    edits += comparison.edits;
    truth_tokens += comparison.truth_tokens;
  }
  EXPECT_GE(1.0 - static_cast<double>(edits) / truth_tokens, 0.99);
}

INSTANTIATE_TEST_SUITE_P(Families, RulesTokenAccuracyTest,
                         ::testing::Combine(::testing::Values("stack-blocks-in-zone", "blocks-in-bowls",
                                                              "symmetric-letters", "assemble-kit"),
                                            ::testing::Values(tasks::Split::kTrain, tasks::Split::kEval)));

}  // namespace
}  // namespace exs2d::subtask
