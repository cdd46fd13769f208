// PhysicalBound on the real family generators and the sim cell: never below the DAG's count bound, one round
// per block where only one arm reaches a stack's zone, the same answer on every call, and errors naming what
// is wrong.
#include "tools/bench/physical_bound.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace exs2d::bench {
namespace {

using ::testing::HasSubstr;

std::string CellFile() {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return std::string(root != nullptr ? root : ".") + "/deploy/cells/sim_default.yaml";
}

TEST(PhysicalBoundTest, NeverBelowTheCountBoundAndOneArmStacksTakeARoundPerBlock) {
  absl::StatusOr<std::unique_ptr<PhysicalBound>> bound = PhysicalBound::Create(CellFile());
  ASSERT_TRUE(bound.ok()) << bound.status();
  int one_sided_stacks = 0, reach_total = 0, physical_total = 0;
  for (const std::string family :
       {"stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters", "assemble-kit"}) {
    for (uint64_t seed = 1000; seed < 1020; ++seed) {
      SCOPED_TRACE(family + " seed " + std::to_string(seed));
      absl::StatusOr<EpisodeBound> b = (*bound)->Compute(family, seed, "eval");
      ASSERT_TRUE(b.ok()) << b.status();
      EXPECT_GE(b->rounds, (b->subtasks + 1) / 2);
      EXPECT_LE(b->rounds, 2 * b->subtasks);  // At most two legs per subtask.
      // The closed-form reach bound accepts every pose the planner's IK filter accepts: never above it.
      EXPECT_GE(b->reach_rounds, (b->subtasks + 1) / 2);
      EXPECT_LE(b->reach_rounds, b->rounds);
      reach_total += b->reach_rounds;
      physical_total += b->rounds;
      ASSERT_EQ(b->only_by_arm.size(), 2u);
      if (family == "stack-blocks-in-zone") {
        // A chain: two arms pipeline it in ceil(n / 2) rounds, unless one arm does every block.
        for (int k = 0; k < 2; ++k) {
          if (b->only_by_arm[k] == b->subtasks) {
            ++one_sided_stacks;
            EXPECT_EQ(b->rounds, b->subtasks);
          }
        }
      }
    }
  }
  EXPECT_GT(one_sided_stacks, 0) << "no eval stack among seeds 1000..1019 has a zone only one arm reaches";
  std::printf("physical bound %d rounds, closed-form reach bound %d rounds over 80 episodes\n", physical_total,
              reach_total);
}

TEST(PhysicalBoundTest, RepeatsItselfAndFollowsTheSplit) {
  absl::StatusOr<std::unique_ptr<PhysicalBound>> bound = PhysicalBound::Create(CellFile());
  ASSERT_TRUE(bound.ok()) << bound.status();
  absl::StatusOr<EpisodeBound> first = (*bound)->Compute("blocks-in-bowls", 1003, "eval");
  absl::StatusOr<EpisodeBound> again = (*bound)->Compute("blocks-in-bowls", 1003, "eval");
  ASSERT_TRUE(first.ok() && again.ok());
  EXPECT_EQ(first->rounds, again->rounds);
  EXPECT_EQ(first->relays, again->relays);
  EXPECT_TRUE((*bound)->Compute("blocks-in-bowls", 1003, "train").ok());
}

TEST(PhysicalBoundTest, UnknownFamilySplitOrCellFileAreErrors) {
  absl::StatusOr<std::unique_ptr<PhysicalBound>> bound = PhysicalBound::Create(CellFile());
  ASSERT_TRUE(bound.ok()) << bound.status();
  EXPECT_EQ((*bound)->Compute("stack-of-pancakes", 1, "eval").status().code(), absl::StatusCode::kNotFound);
  absl::StatusOr<EpisodeBound> split = (*bound)->Compute("assemble-kit", 1, "holdout");
  EXPECT_EQ(split.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(split.status().message()), HasSubstr("holdout"));
  EXPECT_FALSE(PhysicalBound::Create("/nonexistent/cell.yaml").ok());
}

}  // namespace
}  // namespace exs2d::bench
