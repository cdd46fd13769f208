// DemoDataset: what Open reads, and concurrent ReadEpisode calls (a data loader's threads) agree.
#include "common/demos/demo_dataset.h"

#include <thread>

#include "common/demos/test/demo_test_data.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::demos {
namespace {

TEST(DemoDatasetTest, OpenOfAMissingFolderIsNotFound) {
  auto dataset = DemoDataset::Open(testing::FreshTempDir("missing") + "/nothing_here");
  EXPECT_EQ(dataset.status().code(), absl::StatusCode::kNotFound);
}

TEST(DemoDatasetTest, ConcurrentReadsAgree) {
  const std::string dir = testing::FreshTempDir("concurrent");
  testing::WriteSmallDataset(dir);
  auto dataset = DemoDataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  std::vector<absl::StatusOr<DemoEpisode>> results(4, absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] { results[t] = dataset->ReadEpisode(t % 2); });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) {
    ASSERT_TRUE(results[t].ok()) << results[t].status();
    const DemoEpisode& reference = *results[t % 2];
    ASSERT_EQ(results[t]->steps.size(), reference.steps.size());
    for (size_t i = 0; i < reference.steps.size(); ++i) {
      EXPECT_EQ(cv::norm(results[t]->steps[i].observation.color_rgb8, reference.steps[i].observation.color_rgb8,
                         cv::NORM_INF),
                0.0);
    }
  }
}

}  // namespace
}  // namespace exs2d::demos
