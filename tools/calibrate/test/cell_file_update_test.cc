// exs2d_calibrate --cell: a calibration written into the shipped lab cell file in place. The file still
// loads, with the calibrated pose and intrinsics and the driver block it had; every other line is kept byte
// for byte; a second calibration replaces the first one's lines and comments instead of piling them up.
#include "tools/calibrate/cell_file_update.h"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "common/cell/cell_config.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/calibrate/camera_calibration.h"

namespace exs2d::calibrate {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr && root[0] != '\0' ? std::string(root) : std::string(".")) + "/" + relative;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A calibrated camera 0.88 m above (0.31, 0.02), looking down, with a 452 px focal length and some
// distortion.
std::string Block(double fx_px, const std::string& comment) {
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
  camera.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  camera.translation() = Eigen::Vector3d(0.31, 0.02, 0.88);
  cv::Mat k = (cv::Mat_<double>(3, 3) << fx_px, 0, 321.5, 0, fx_px + 1.0, 238.25, 0, 0, 1);
  cv::Mat distortion = (cv::Mat_<double>(1, 5) << 0.01, -0.02, 0.0, 0.0, 0.003);
  return CameraBlockYaml(camera, PinholeIntrinsics{k, distortion, cv::Size(640, 480)}, 0.05, 4.0, comment);
}

// The lines of `text` that are not a calibrated key or a calibration comment of the camera block.
std::vector<std::string> Kept(const std::string& text) {
  std::vector<std::string> kept;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    bool calibrated =
        absl::StartsWith(line, "  # exs2d_calibrate ") || absl::StartsWith(line, "  # distortion (k1");
    for (const char* key : kCalibratedCameraKeys)
      calibrated = calibrated || absl::StartsWith(line, std::string("  ") + key + ":");
    if (!calibrated) kept.emplace_back(line);
  }
  return kept;
}

TEST(CellFileUpdateTest, TheLabCellGetsTheCalibrationAndKeepsEverythingElse) {
  const std::string path = SourcePath("deploy/cells/pro630_lab.yaml");
  const std::string before = ReadFile(path);
  ASSERT_FALSE(before.empty()) << path;
  absl::StatusOr<cell::CellConfig> original = cell::LoadCellConfigFile(path);
  ASSERT_TRUE(original.ok()) << original.status();

  absl::StatusOr<std::string> after =
      ReplaceCameraBlock(before, Block(452.0, "exs2d_calibrate handeye: first"));
  ASSERT_TRUE(after.ok()) << after.status();
  absl::StatusOr<cell::CellConfig> updated = cell::ParseCellConfig(*after, SourcePath("deploy/cells"));
  ASSERT_TRUE(updated.ok()) << updated.status();
  const cell::CameraConfig& camera = updated->camera;
  EXPECT_NEAR(camera.position_m.x(), 0.31, 1e-9);
  EXPECT_NEAR(camera.position_m.y(), 0.02, 1e-9);
  EXPECT_NEAR(camera.position_m.z(), 0.88, 1e-9);
  EXPECT_NEAR((camera.orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-9) << "looking down";
  EXPECT_NEAR(camera.intrinsics.fx_px, 452.0, 1e-3);
  EXPECT_NEAR(camera.intrinsics.fy_px, 453.0, 1e-3);
  EXPECT_NEAR(camera.intrinsics.cx_px, 321.5, 1e-3);
  EXPECT_NEAR(camera.intrinsics.cy_px, 238.25, 1e-3);
  EXPECT_NEAR(camera.intrinsics.depth_min_m, 0.05, 1e-9);
  EXPECT_NEAR(camera.intrinsics.depth_max_m, 4.0, 1e-9);
  // The driver block and the rest of the cell are what they were.
  EXPECT_EQ(camera.driver.type, original->camera.driver.type);
  EXPECT_EQ(camera.driver.color_device, original->camera.driver.color_device);
  EXPECT_EQ(camera.driver.depth_intrinsics, original->camera.driver.depth_intrinsics);
  EXPECT_EQ(updated->arms.size(), original->arms.size());
  EXPECT_EQ(Kept(*after), Kept(before)) << "every other line, comments included, byte for byte";
  EXPECT_THAT(*after, HasSubstr("  # exs2d_calibrate handeye: first\n"));
  EXPECT_THAT(*after, HasSubstr("  # distortion (k1 k2 p1 p2 k3"));

  // A second calibration replaces the first; doing it again changes nothing.
  absl::StatusOr<std::string> again =
      ReplaceCameraBlock(*after, Block(449.0, "exs2d_calibrate handeye: second"));
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_THAT(*again, Not(HasSubstr("first"))) << "the first calibration's comment is gone";
  EXPECT_EQ(Kept(*again), Kept(before));
  absl::StatusOr<cell::CellConfig> second = cell::ParseCellConfig(*again, SourcePath("deploy/cells"));
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_NEAR(second->camera.intrinsics.fx_px, 449.0, 1e-3);
  absl::StatusOr<std::string> same =
      ReplaceCameraBlock(*again, Block(449.0, "exs2d_calibrate handeye: second"));
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(*same, *again);
}

TEST(CellFileUpdateTest, AFileItCannotUpdateSafelyIsRefusedSayingWhy) {
  const std::string block = Block(452.0, "exs2d_calibrate extrinsics: x");
  EXPECT_THAT(ReplaceCameraBlock("name: c\narms: []\n", block).status().message(),
              HasSubstr("no top-level `camera:` block"));
  EXPECT_THAT(ReplaceCameraBlock("name: c\ncamera: {position_m: [0, 0, 1]}\n", block).status().message(),
              HasSubstr("flow style"));
  EXPECT_THAT(ReplaceCameraBlock("name: c\ncamera:\n    position_m: [0, 0, 1]\n", block).status().message(),
              HasSubstr("indented by 4 spaces"));
  EXPECT_EQ(ReplaceCameraBlock("name: c\ncamera:\n  position_m: [0, 0, 1]\n", "position_m: [1, 2, 3]\n")
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::calibrate
