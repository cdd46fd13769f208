#include "common/demos/test/demo_test_data.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_writer.h"
#include "gtest/gtest.h"

namespace exs2d::demos::testing {

std::string FreshTempDir(const std::string& name) {
  static std::atomic<int> counter{0};
  const char* root = std::getenv("TEST_TMPDIR");
  const std::filesystem::path base =
      root != nullptr ? std::filesystem::path(root) : std::filesystem::temp_directory_path();
  const std::filesystem::path dir =
      base / absl::StrCat("exs2d_demos_test_", ::getpid(), "_", counter.fetch_add(1), "_", name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

DatasetInfo MakeInfo() {
  DatasetInfo info;
  info.source = DemoSource::kSimOracle;
  info.split = "train";
  info.seed = 11;
  info.families = {"blocks-in-bowls", "assemble-kit"};
  info.created_by = "demo_test --demos=2";
  return info;
}

EpisodeHeader MakeHeader(const std::string& id, const std::string& family, uint64_t seed) {
  EpisodeHeader header;
  header.id = id;
  header.family = family;
  header.seed = seed;
  header.split = "train";
  header.instruction = absl::StrCat("put the blocks in the bowls (seed ", seed, ")");
  header.cell_id = "sim-cell";
  header.workspace = {0.14, 0.49, -0.45, 0.45, 0.0, 0.28};
  header.intrinsics = {64, 48, 55.5, 55.5, 31.5, 23.75, 0.05, 3.0};
  header.camera_in_world = Eigen::Isometry3d::Identity();
  header.camera_in_world.linear() = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(0.1234567, Eigen::Vector3d::UnitZ()))
                                        .toRotationMatrix();
  header.camera_in_world.translation() = Eigen::Vector3d(0.315, 0.0123456789, 1.2);
  return header;
}

DemoStep MakeStep(const EpisodeHeader& header, int index) {
  DemoStep step;
  step.index = index;
  cv::RNG rng(static_cast<uint64_t>(header.seed * 1000 + index + 1));
  step.observation.color_rgb8 = cv::Mat(header.intrinsics.height_px, header.intrinsics.width_px, CV_8UC3);
  rng.fill(step.observation.color_rgb8, cv::RNG::UNIFORM, 0, 256);
  step.observation.depth_m = cv::Mat(header.intrinsics.height_px, header.intrinsics.width_px, CV_32FC1);
  for (int r = 0; r < step.observation.depth_m.rows; ++r) {
    for (int c = 0; c < step.observation.depth_m.cols; ++c) {
      // Whole 0.1 mm steps up to 6.5535 m, a few invalid (0) pixels.
      const int steps = (r * 7 + c * 13 + index) % 11 == 0 ? 0 : rng.uniform(1, 65536);
      step.observation.depth_m.at<float>(r, c) = static_cast<float>(steps * kDepthScaleM);
    }
  }
  step.observation.intrinsics = header.intrinsics;
  step.observation.camera_in_world = header.camera_in_world;
  step.observation.capture_time = absl::FromUnixNanos(int64_t{1700000000123456789} + index * 1000000007LL);
  step.observation.cell_id = header.cell_id;
  step.subtask.id = absl::StrCat("s", index + 1);
  step.subtask.text = absl::StrCat("put the red block ", index, " in the red bowl");
  step.subtask.pick = {absl::StrCat("block_red_", index), domain::ObjectCategory::kBlock, "red", "",
                       absl::StrCat("red block ", index)};
  step.subtask.target = {"bowl_red_0", domain::ObjectCategory::kBowl, "red", "", "red bowl"};
  if (index > 0) step.subtask.predecessors = {absl::StrCat("s", index)};
  step.pick = {Eigen::Vector3d(0.2 + 0.01 * index, -0.1234567890123, 0.04), 0.3 + index,
               step.subtask.pick.object_id};
  step.place = {Eigen::Vector3d(0.4, 0.2, 0.0021), -1.0 / 3.0, "bowl_red_0"};
  TruthObject block{step.subtask.pick.object_id,
                    domain::ObjectCategory::kBlock,
                    "red",
                    "",
                    "red block",
                    true,
                    Eigen::Vector3d(0.2, -0.1, 0.0),
                    0.3,
                    Eigen::Vector3d(0.04, 0.04, 0.04)};
  TruthObject letter{"letter_E",
                     domain::ObjectCategory::kLetter,
                     "blue",
                     "E",
                     "blue E",
                     true,
                     Eigen::Vector3d(0.3, 0.1, 0.0),
                     -2.5,
                     Eigen::Vector3d(0.06, 0.08, 0.015)};
  TruthObject bowl{"bowl_red_0",
                   domain::ObjectCategory::kBowl,
                   "red",
                   "",
                   "red bowl",
                   false,
                   Eigen::Vector3d(0.4, 0.2, 0.0),
                   0.0,
                   Eigen::Vector3d(0.12, 0.12, 0.035)};
  step.truth = {block, letter, bowl};
  step.reward_before = index / 4.0;
  step.reward_after = (index + 1) / 4.0;
  return step;
}

void WriteSmallDataset(const std::string& dir) {
  auto writer = DemoWriter::Create(dir, MakeInfo());
  ASSERT_TRUE(writer.ok()) << writer.status();
  const EpisodeHeader a = MakeHeader("ep_a", "blocks-in-bowls", 11);
  ASSERT_TRUE((*writer)->BeginEpisode(a).ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*writer)->AddStep(MakeStep(a, i)).ok());
  ASSERT_TRUE((*writer)->EndEpisode().ok());
  const EpisodeHeader b = MakeHeader("ep_b", "assemble-kit", 12);
  ASSERT_TRUE((*writer)->BeginEpisode(b).ok());
  for (int i = 0; i < 2; ++i) ASSERT_TRUE((*writer)->AddStep(MakeStep(b, i)).ok());
  ASSERT_TRUE((*writer)->EndEpisode().ok());
  ASSERT_TRUE((*writer)->Close().ok());
}

}  // namespace exs2d::demos::testing
