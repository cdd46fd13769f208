#include "common/cell/cell_config.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::cell {
namespace {

using ::testing::HasSubstr;

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr && root[0] != '\0' ? std::string(root) : std::string(".")) + "/" + relative;
}

constexpr char kValid[] = R"(
name: test_cell
arms:
  - name: left
    urdf: ../robots/pro630.urdf
    base_link: base_link
    tool_frame: tool_tip
    base: {position_m: [0.0, 0.25, 0.0], yaw_rad: 0.5}
    park_joints_deg: [0, -90, 90, -90, -90, 0]
    hardware: {host: 10.0.0.2, port: 5001, suction_pin: 0}
  - name: right
    urdf: /abs/pro630.urdf
    base_link: base_link
    tool_frame: tool_tip
    base: {position_m: [0.0, -0.25, 0.0], quaternion_wxyz: [0.7071068, 0, 0, 0.7071068]}
    hardware: {host: 10.0.0.3, port: 5002, suction_pin: 1}
workspace: {x_m: [0.14, 0.49], y_m: [-0.45, 0.45], z_max_m: 0.28, pixel_size_m: 0.003125}
safety_envelope: {margin_xy_m: 0.2, z_min_m: -0.01, z_max_m: 0.9}
table: {center_m: [0.2, 0.0, -0.025], size_m: [1.1, 1.4, 0.05]}
obstacles:
  - {name: mast, center_m: [-0.2, 0.0, 0.5], size_m: [0.05, 0.05, 1.0], yaw_rad: 0.1}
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
)";

// Replaces the first occurrence of `from` in the valid document.
std::string Mutate(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

void ExpectInvalid(const std::string& yaml, const std::string& key, const std::string& reason) {
  absl::StatusOr<CellConfig> config = ParseCellConfig(yaml, "/cells");
  ASSERT_FALSE(config.ok()) << "expected an error for " << key;
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(config.status().message(), HasSubstr(key));
  EXPECT_THAT(config.status().message(), HasSubstr(reason));
}

TEST(CellConfigTest, ParsesEveryField) {
  absl::StatusOr<CellConfig> config = ParseCellConfig(kValid, "/cells");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->name, "test_cell");
  ASSERT_EQ(config->arms.size(), 2u);
  const ArmConfig& left = config->arms[0];
  EXPECT_EQ(left.name, "left");
  EXPECT_EQ(left.urdf_path, "/robots/pro630.urdf");
  EXPECT_EQ(config->arms[1].urdf_path, "/abs/pro630.urdf");
  EXPECT_EQ(left.tool_frame, "tool_tip");
  EXPECT_LT((left.base_in_world.translation() - Eigen::Vector3d(0, 0.25, 0)).norm(), 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(left.base_in_world.linear()).angle(), 0.5, 1e-12);
  ASSERT_EQ(left.park_joints_rad.size(), 6u);
  EXPECT_NEAR(left.park_joints_rad[1], -M_PI / 2, 1e-12);
  EXPECT_TRUE(config->arms[1].park_joints_rad.empty());
  // 90 deg about z from the quaternion.
  EXPECT_LT((config->arms[1].base_in_world.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            1e-6);
  EXPECT_EQ(left.hardware.host, "10.0.0.2");
  EXPECT_EQ(left.hardware.port, 5001);
  EXPECT_EQ(config->arms[1].hardware.suction_pin, 1);
  EXPECT_EQ(config->workspace.heightmap_rows(), 288);
  EXPECT_EQ(config->workspace.heightmap_cols(), 112);
  EXPECT_TRUE(config->workspace.Contains(0.3, 0.0));
  EXPECT_FALSE(config->workspace.Contains(0.1, 0.0));
  EXPECT_DOUBLE_EQ(config->safety_envelope.margin_xy_m, 0.2);
  EXPECT_DOUBLE_EQ(config->safety_envelope.z_min_m, -0.01);
  EXPECT_DOUBLE_EQ(config->safety_envelope.z_max_m, 0.9);
  EXPECT_EQ(config->table.name, "table");
  EXPECT_LT((config->table.size_m - Eigen::Vector3d(1.1, 1.4, 0.05)).norm(), 1e-12);
  ASSERT_EQ(config->obstacles.size(), 1u);
  EXPECT_EQ(config->obstacles[0].name, "mast");
  EXPECT_EQ(config->camera.intrinsics.width_px, 640);
  EXPECT_DOUBLE_EQ(config->camera.intrinsics.fx_px, 450.0);
  EXPECT_DOUBLE_EQ(config->camera.intrinsics.depth_max_m, 10.0);
  EXPECT_EQ(config->FindArm("right"), &config->arms[1]);
  EXPECT_EQ(config->FindArm("middle"), nullptr);
}

TEST(CellConfigTest, CameraLooksStraightDownWithColumnsAlongMinusY) {
  absl::StatusOr<CellConfig> config = ParseCellConfig(kValid, "/cells");
  ASSERT_TRUE(config.ok()) << config.status();
  const Eigen::Isometry3d camera = config->camera.camera_in_world();
  EXPECT_LT((camera.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);  // Optical axis.
  EXPECT_LT((camera.linear().col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-9);  // Image columns.
  EXPECT_LT((camera.linear().col(1) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-9);  // Image rows.
}

TEST(CellConfigTest, LoadsTheShippedCellFiles) {
  for (const std::string name : {"sim_default", "pro630_lab", "sim_gripper", "pro630_lab_gripper"}) {
    absl::StatusOr<CellConfig> config = LoadCellConfigFile(SourcePath("deploy/cells/" + name + ".yaml"));
    ASSERT_TRUE(config.ok()) << config.status();
    EXPECT_EQ(config->name, name);
    ASSERT_NE(config->FindArm("left"), nullptr);
    ASSERT_NE(config->FindArm("right"), nullptr);
    EXPECT_NEAR(config->FindArm("left")->base_in_world.translation().y(), 0.25, 1e-12);
    EXPECT_NEAR(config->FindArm("right")->base_in_world.translation().y(), -0.25, 1e-12);
    EXPECT_DOUBLE_EQ(config->workspace.x_min_m, 0.14);
    EXPECT_DOUBLE_EQ(config->workspace.y_max_m, 0.45);
    EXPECT_DOUBLE_EQ(config->camera.position_m.z(), 0.90);
    // The arm gateway's former defaults, now the cell's.
    EXPECT_DOUBLE_EQ(config->safety_envelope.margin_xy_m, 0.25);
    EXPECT_DOUBLE_EQ(config->safety_envelope.z_min_m, -0.005);
    EXPECT_DOUBLE_EQ(config->safety_envelope.z_max_m, 1.0);
    // The *_gripper cells are the same cells with parallel grippers on both arms.
    const bool gripper = name.find("gripper") != std::string::npos;
    for (const ArmConfig& arm : config->arms)
      EXPECT_EQ(arm.end_effector.is_parallel_gripper(), gripper) << name;
  }
}

TEST(CellConfigTest, EndEffectorDefaultsToSuctionAndParsesAParallelGripper) {
  absl::StatusOr<CellConfig> suction = ParseCellConfig(kValid, "/cells");
  ASSERT_TRUE(suction.ok()) << suction.status();
  EXPECT_EQ(suction->arms[0].end_effector.type, EndEffectorType::kSuction);
  ASSERT_TRUE(ParseCellConfig(Mutate("    hardware: {host: 10.0.0.2",
                                     "    end_effector: suction\n    hardware: {host: 10.0.0.2"),
                              "/cells")
                  .ok());

  const std::string gripper_yaml =
      Mutate("    hardware: {host: 10.0.0.2, port: 5001, suction_pin: 0}",
             "    end_effector: {type: parallel_gripper, stroke_m: 0.07, finger_length_m: 0.04, "
             "finger_width_m: 0.02,\n"
             "                   grasp_depth_m: 0.015, interface: 485, settle_s: 0.5, speed_percent: 80}\n"
             "    hardware: {host: 10.0.0.2, port: 5001}");
  absl::StatusOr<CellConfig> gripper = ParseCellConfig(gripper_yaml, "/cells");
  ASSERT_TRUE(gripper.ok()) << gripper.status();
  const EndEffectorConfig& effector = gripper->arms[0].end_effector;
  EXPECT_TRUE(effector.is_parallel_gripper());
  EXPECT_DOUBLE_EQ(effector.gripper.stroke_m, 0.07);
  EXPECT_DOUBLE_EQ(effector.gripper.finger_length_m, 0.04);
  EXPECT_DOUBLE_EQ(effector.gripper.finger_width_m, 0.02);
  EXPECT_DOUBLE_EQ(effector.gripper.grasp_depth_m, 0.015);
  EXPECT_DOUBLE_EQ(effector.gripper.finger_thickness_m, 0.008) << "optional, 8 mm when absent";
  EXPECT_EQ(effector.gripper.interface, GripperInterface::kRs485);
  EXPECT_DOUBLE_EQ(effector.gripper.settle_s, 0.5);
  EXPECT_EQ(effector.gripper.speed_percent, 80);
  EXPECT_EQ(gripper->arms[1].end_effector.type, EndEffectorType::kSuction);

  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = gripper_yaml;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  };
  ExpectInvalid(with("type: parallel_gripper", "type: vacuum"), "arms[0].end_effector.type",
                "unknown end effector");
  ExpectInvalid(with("stroke_m: 0.07", "stroke_m: 0"), "arms[0].end_effector.stroke_m", "(0, 0.25]");
  ExpectInvalid(with("stroke_m: 0.07, ", ""), "arms[0].end_effector.stroke_m", "missing");
  ExpectInvalid(with("finger_length_m: 0.04", "finger_length_m: 0.5"), "arms[0].end_effector.finger_length_m",
                "(0, 0.2]");
  ExpectInvalid(with("finger_width_m: 0.02", "finger_width_m: -0.02"), "arms[0].end_effector.finger_width_m",
                "(0, 0.1]");
  ExpectInvalid(with("grasp_depth_m: 0.015", "grasp_depth_m: 0.05"), "arms[0].end_effector.grasp_depth_m",
                "(0, 0.04]");
  ExpectInvalid(with("finger_width_m: 0.02", "finger_width_m: 0.02, finger_thickness_m: 0.06"),
                "arms[0].end_effector.finger_thickness_m", "(0, 0.05]");
  absl::StatusOr<CellConfig> thick = ParseCellConfig(
      with("finger_width_m: 0.02", "finger_width_m: 0.02, finger_thickness_m: 0.012"), "/cells");
  ASSERT_TRUE(thick.ok()) << thick.status();
  EXPECT_DOUBLE_EQ(thick->arms[0].end_effector.gripper.finger_thickness_m, 0.012);
  EXPECT_NEAR(effector.gripper.max_carry_tilt_rad, 30.0 * M_PI / 180.0, 1e-12) << "optional, 30 degrees";
  ExpectInvalid(with("finger_width_m: 0.02", "finger_width_m: 0.02, max_carry_tilt_deg: 0"),
                "arms[0].end_effector.max_carry_tilt_deg", "(0, 180]");
  absl::StatusOr<CellConfig> upright =
      ParseCellConfig(with("finger_width_m: 0.02", "finger_width_m: 0.02, max_carry_tilt_deg: 45"), "/cells");
  ASSERT_TRUE(upright.ok()) << upright.status();
  EXPECT_NEAR(upright->arms[0].end_effector.gripper.max_carry_tilt_rad, M_PI / 4, 1e-12);
  ExpectInvalid(with("interface: 485", "interface: usb"), "arms[0].end_effector.interface", "io or 485");
  ExpectInvalid(with("interface: 485, ", ""), "arms[0].end_effector.interface", "missing");
  ExpectInvalid(with("settle_s: 0.5", "settle_s: 0"), "arms[0].end_effector.settle_s", "(0, 10]");
  ExpectInvalid(with("speed_percent: 80", "speed_percent: 101"), "arms[0].end_effector.speed_percent",
                "1..100");
  ExpectInvalid(with("settle_s: 0.5", "settle: 0.5"), "arms[0].end_effector.settle", "unknown key");
  ExpectInvalid(with("port: 5001}", "port: 5001, suction_pin: 0}"), "arms[0].hardware.suction_pin",
                "not used with a parallel_gripper");
  ExpectInvalid(Mutate("    hardware: {host: 10.0.0.2",
                       "    end_effector: parallel_gripper\n    hardware: {host: 10.0.0.2"),
                "arms[0].end_effector.stroke_m", "missing");
  ExpectInvalid(
      Mutate("    hardware: {host: 10.0.0.2", "    end_effector: [1]\n    hardware: {host: 10.0.0.2"),
      "arms[0].end_effector", "expected suction, parallel_gripper");
}

TEST(CellConfigTest, MissingFileIsNotFound) {
  EXPECT_EQ(LoadCellConfigFile("/nonexistent/cell.yaml").status().code(), absl::StatusCode::kNotFound);
}

TEST(CellConfigTest, BadValuesNameTheKeyAndTheReason) {
  ExpectInvalid("arms: [unclosed", "malformed YAML", "line");
  ExpectInvalid("- just\n- a list\n", "cell", "mapping");
  ExpectInvalid(Mutate("name: test_cell", "nome: test_cell"), "nome", "unknown key");
  ExpectInvalid(Mutate("name: test_cell\n", ""), "name", "missing");
  ExpectInvalid(Mutate("name: left", "name: Left Arm"), "arms[0].name", "[a-z0-9_]+");
  ExpectInvalid(Mutate("park_joints_deg:", "home_joints_deg:"), "arms[0].home_joints_deg",
                "renamed park_joints_deg");
  ExpectInvalid(Mutate("name: right", "name: left"), "arms[1].name", "duplicate");
  ExpectInvalid(Mutate("position_m: [0.0, 0.25, 0.0]", "position_m: [0.0, 0.25]"), "arms[0].base.position_m",
                "3 numbers");
  ExpectInvalid(Mutate("position_m: [0.0, 0.25, 0.0]", "position_m: [0.0, abc, 0.0]"),
                "arms[0].base.position_m[1]", "finite number");
  ExpectInvalid(Mutate("yaw_rad: 0.5}", "yaw_rad: 0.5, quaternion_wxyz: [1, 0, 0, 0]}"), "arms[0].base",
                "not both");
  ExpectInvalid(Mutate(", yaw_rad: 0.5}", "}"), "arms[0].base.yaw_rad", "missing");
  ExpectInvalid(Mutate("[0.7071068, 0, 0, 0.7071068]", "[1, 0, 0, 1]"), "arms[1].base.quaternion_wxyz",
                "unit quaternion");
  ExpectInvalid(Mutate("port: 5001", "port: 70000"), "arms[0].hardware.port", "1..65535");
  ExpectInvalid(Mutate("port: 5001", "port: fifty"), "arms[0].hardware.port", "integer");
  ExpectInvalid(Mutate("suction_pin: 0", "suction_pin: 64"), "arms[0].hardware.suction_pin", "0..63");
  ExpectInvalid(Mutate("host: 10.0.0.2, ", ""), "arms[0].hardware.host", "missing");
  ExpectInvalid(Mutate("x_m: [0.14, 0.49]", "x_m: [0.49, 0.14]"), "workspace.x_m", "min < max");
  ExpectInvalid(Mutate("z_max_m: 0.28", "z_max_m: -1"), "workspace.z_max_m", "> 0");
  ExpectInvalid(Mutate("margin_xy_m: 0.2", "margin_xy_m: -0.1"), "safety_envelope.margin_xy_m", ">= 0");
  ExpectInvalid(Mutate("z_max_m: 0.9", "z_max_m: -0.02"), "safety_envelope.z_max_m", "> safety_envelope.z_min_m");
  ExpectInvalid(Mutate("z_min_m: -0.01, ", ""), "safety_envelope.z_min_m", "missing");
  ExpectInvalid(Mutate("margin_xy_m: 0.2", "margin_m: 0.2"), "safety_envelope.margin_m", "unknown key");
  ExpectInvalid(Mutate("safety_envelope: {margin_xy_m: 0.2, z_min_m: -0.01, z_max_m: 0.9}\n", ""), "safety_envelope",
                "missing");
  ExpectInvalid(Mutate("size_m: [1.1, 1.4, 0.05]", "size_m: [1.1, 0, 0.05]"), "table.size_m", "> 0");
  ExpectInvalid(Mutate("{name: mast, ", "{"), "obstacles[0].name", "missing");
  ExpectInvalid(Mutate("{name: mast, ", "{name: table, "), "obstacles[0].name", "duplicate");
  ExpectInvalid(Mutate("fx_px: 450.0", "fx_px: 0"), "camera.fx_px", "> 0");
  ExpectInvalid(Mutate("cx_px: 320.0", "cx_px: 900"), "camera.cx_px", "image width");
  ExpectInvalid(Mutate("depth_range_m: [0.01, 10.0]", "depth_range_m: [0.0, 10.0]"), "camera.depth_range_m",
                "> 0");
  ExpectInvalid(Mutate("width_px: 640", "width_px: 640.5"), "camera.width_px", "integer");
  ExpectInvalid(Mutate("arms:\n  - name: left", "arms: []\nunused:\n  - name: left"), "unused", "unknown key");
}

}  // namespace
}  // namespace exs2d::cell
