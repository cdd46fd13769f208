// The cell file's optional camera.driver block (CameraDriverConfig): parsed per type, unknown keys and bad
// values rejected naming the key, relative folders resolved against the file's directory.
#include <string>

#include "common/cell/cell_config.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::cell {
namespace {

using ::testing::HasSubstr;

std::string Cell(const std::string& driver) {
  return R"(
name: c
arms:
  - name: left
    urdf: a.urdf
    base_link: base_link
    tool_frame: tool_tip
    base: {position_m: [0, 0.25, 0], yaw_rad: 0}
    hardware: {host: 10.0.0.2, port: 5001, suction_pin: 0}
workspace: {x_m: [0.14, 0.49], y_m: [-0.45, 0.45], z_max_m: 0.28, pixel_size_m: 0.003125}
safety_envelope: {margin_xy_m: 0.2, z_min_m: -0.01, z_max_m: 0.9}
table: {center_m: [0.2, 0.0, -0.025], size_m: [1.1, 1.4, 0.05]}
camera:
  position_m: [0.315, 0.0, 0.90]
  quaternion_wxyz: [0.0, 0.7071067811865476, -0.7071067811865476, 0.0]
  width_px: 640
  height_px: 480
  fx_px: 450.0
  fy_px: 450.0
  cx_px: 320.0
  cy_px: 240.0
  depth_range_m: [0.01, 10.0]
)" + driver;
}

TEST(CameraDriverConfigTest, AbsentBlockMeansNoDriver) {
  absl::StatusOr<CellConfig> config = ParseCellConfig(Cell(""), "/cells");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->camera.driver.type, "");
}

TEST(CameraDriverConfigTest, V4l2BlockIsParsed) {
  absl::StatusOr<CellConfig> config = ParseCellConfig(Cell(R"(  driver:
    type: v4l2
    color_device: /dev/video4
    depth_device: /dev/video2
    depth_intrinsics: {width_px: 640, height_px: 480, fx_px: 390.0, fy_px: 391.0, cx_px: 321.0, cy_px: 239.0}
    depth_to_color: {position_m: [-0.059, 0.0, 0.0], quaternion_wxyz: [1, 0, 0, 0]}
    depth_scale_m: 0.001
    median_frames: 5
    max_frame_age_s: 0.2
    record_folder: sessions/today
)"), "/cells");
  ASSERT_TRUE(config.ok()) << config.status();
  const CameraDriverConfig& driver = config->camera.driver;
  EXPECT_EQ(driver.type, "v4l2");
  EXPECT_EQ(driver.color_device, "/dev/video4");
  EXPECT_EQ(driver.depth_device, "/dev/video2");
  EXPECT_EQ(driver.depth_intrinsics.fy_px, 391.0);
  EXPECT_DOUBLE_EQ(driver.depth_in_color.translation().x(), -0.059);
  EXPECT_EQ(driver.median_frames, 5);
  EXPECT_DOUBLE_EQ(driver.max_frame_age_s, 0.2);
  EXPECT_EQ(driver.record_folder, "/cells/sessions/today");
}

TEST(CameraDriverConfigTest, ReplayFolderIsResolvedAgainstTheCellFile) {
  absl::StatusOr<CellConfig> config =
      ParseCellConfig(Cell("  driver: {type: replay, folder: ../sessions/s1, loop: false}\n"), "/lab/cells");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->camera.driver.replay_folder, "/lab/sessions/s1");
  EXPECT_FALSE(config->camera.driver.replay_loop);
}

TEST(CameraDriverConfigTest, BadBlocksNameTheKey) {
  struct Case {
    std::string driver;
    std::string key;
  };
  const Case cases[] = {
      {"  driver: {type: kinect}\n", "camera.driver.type"},
      {"  driver: {type: replay}\n", "camera.driver.folder"},
      {"  driver: {type: replay, folder: x, color_device: /dev/video0}\n", "camera.driver.color_device"},
      {"  driver: {type: librealsense, serial: ''}\n", "camera.driver.serial"},
      {"  driver: {type: replay, folder: x, loop: maybe}\n", "camera.driver.loop"},
      {"  driver:\n    type: v4l2\n    color_device: /dev/video4\n    depth_device: /dev/video2\n"
       "    depth_intrinsics: {width_px: 640, height_px: 480, fx_px: 390, fy_px: 390, cx_px: 320, cy_px: 240}\n"
       "    depth_to_color: {position_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n"
       "    depth_scale_m: 0.001\n    median_frames: 40\n",
       "camera.driver.median_frames"},
      {"  driver:\n    type: v4l2\n    color_device: /dev/video4\n    depth_device: /dev/video2\n"
       "    depth_intrinsics: {width_px: 640, height_px: 480, fx_px: 390, fy_px: 390, cx_px: 320, cy_px: 240}\n"
       "    depth_scale_m: 0.001\n",
       "camera.driver.depth_to_color"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<CellConfig> config = ParseCellConfig(Cell(c.driver), "/cells");
    EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument) << c.driver;
    EXPECT_THAT(config.status().message(), HasSubstr(c.key)) << c.driver;
  }
}

}  // namespace
}  // namespace exs2d::cell
