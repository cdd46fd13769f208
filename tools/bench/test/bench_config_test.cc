#include "tools/bench/bench_config.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::bench {
namespace {

using ::testing::HasSubstr;

TEST(BenchConfigTest, MainModesMapToTheIssuesOptions) {
  absl::StatusOr<std::vector<BenchConfig>> configs =
      ParseMainModes("sequential, dual paper_greedy,dual:optimal");
  ASSERT_TRUE(configs.ok()) << configs.status();
  ASSERT_EQ(configs->size(), 3u);
  EXPECT_EQ((*configs)[0].name, "sequential");
  EXPECT_EQ((*configs)[0].mode, ExecutionMode::kSequential);
  EXPECT_EQ((*configs)[0].allocation, AllocationMode::kSequential);
  EXPECT_EQ((*configs)[1].name, "dual_paper_greedy");
  EXPECT_EQ((*configs)[1].allocation, AllocationMode::kPaperGreedy);
  EXPECT_EQ((*configs)[2].name, "dual_optimal");
  EXPECT_EQ((*configs)[2].mode, ExecutionMode::kDual);
  EXPECT_EQ((*configs)[2].allocation, AllocationMode::kOptimal);
  EXPECT_EQ((*configs)[2].mask, MaskMode::kAdaptive);
}

TEST(BenchConfigTest, DuplicateModesAreDropped) {
  absl::StatusOr<std::vector<BenchConfig>> configs = ParseMainModes("dual_optimal,optimal");
  ASSERT_TRUE(configs.ok());
  EXPECT_EQ(configs->size(), 1u);
}

TEST(BenchConfigTest, UnknownModeNamesTheFlag) {
  absl::StatusOr<std::vector<BenchConfig>> configs = ParseMainModes("dual_optimal,triple");
  ASSERT_EQ(configs.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(configs.status().message(), HasSubstr("--modes"));
  EXPECT_THAT(configs.status().message(), HasSubstr("triple"));
  EXPECT_EQ(ParseMainModes(" ").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(BenchConfigTest, TableTwoAblationsChangeOneOptionEach) {
  absl::StatusOr<std::vector<BenchConfig>> configs = ParseAblations("table2", "dual_optimal");
  ASSERT_TRUE(configs.ok()) << configs.status();
  ASSERT_EQ(configs->size(), 4u);
  EXPECT_EQ((*configs)[0].name, "no_mask");
  EXPECT_EQ((*configs)[0].mask, MaskMode::kNone);
  EXPECT_EQ((*configs)[0].allocation, AllocationMode::kOptimal);
  EXPECT_EQ((*configs)[1].mask, MaskMode::kFixed);
  EXPECT_EQ((*configs)[2].allocation, AllocationMode::kNoPrecedence);
  EXPECT_EQ((*configs)[2].mask, MaskMode::kAdaptive);
  EXPECT_EQ((*configs)[3].allocation, AllocationMode::kFixed);
  for (const BenchConfig& c : *configs) {
    EXPECT_EQ(c.role, ConfigRole::kAblation);
    EXPECT_EQ(c.mode, ExecutionMode::kDual);
    EXPECT_FALSE(c.infer_precedence);
  }
}

TEST(BenchConfigTest, AblationBaseSetsTheMaskAblationsAllocation) {
  absl::StatusOr<std::vector<BenchConfig>> configs =
      ParseAblations("no_mask,infer_precedence", "dual_paper_greedy");
  ASSERT_TRUE(configs.ok());
  ASSERT_EQ(configs->size(), 2u);
  EXPECT_EQ((*configs)[0].allocation, AllocationMode::kPaperGreedy);
  EXPECT_TRUE((*configs)[1].infer_precedence);
  EXPECT_EQ((*configs)[1].allocation, AllocationMode::kPaperGreedy);
}

TEST(BenchConfigTest, EmptyAblationListIsNone) {
  absl::StatusOr<std::vector<BenchConfig>> configs = ParseAblations("", "dual_optimal");
  ASSERT_TRUE(configs.ok());
  EXPECT_TRUE(configs->empty());
  EXPECT_EQ(ParseAblations("all", "dual_optimal")->size(), 5u);
}

TEST(BenchConfigTest, BadAblationOrBaseIsInvalidArgumentNamingTheFlag) {
  const absl::Status bad_name = ParseAblations("no_gripper", "dual_optimal").status();
  EXPECT_EQ(bad_name.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad_name.message(), HasSubstr("--ablations"));
  const absl::Status bad_base = ParseAblations("no_mask", "sequential").status();
  EXPECT_EQ(bad_base.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad_base.message(), HasSubstr("--ablation_base"));
}

}  // namespace
}  // namespace exs2d::bench
