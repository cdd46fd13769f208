#include "services/arm_gateway/backend_factory.h"

#include "common/cell/workspace_bounds_of.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/elephant/elephant_backend.h"
#include "services/arm_gateway/backends/fake/fake_arm_backend.h"
#include "services/arm_gateway/backends/sim/gateway_sim_backend.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"
#include "services/arm_gateway/camera/camera_registry.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway {
namespace {

std::vector<std::string> JointNames(const robot::RobotModel& robot) {
  std::vector<std::string> names;
  for (const robot::JointInfo& joint : robot.joints()) names.push_back(joint.name);
  return names;
}

absl::StatusOr<CellBackends> MakeFake(const cell::CellModel& cell) {
  fake::FakeArmBackendOptions options;
  for (const cell::CellArm& arm : cell.arms()) {
    fake::FakeArmOptions a;
    a.name = arm.name;
    a.joint_names = JointNames(*arm.robot);
    a.initial_joints_rad = arm.park_joints;
    a.lower_limits_rad = arm.robot->lower_limits();
    a.upper_limits_rad = arm.robot->upper_limits();
    a.base_in_world = arm.base_in_world;
    std::shared_ptr<const robot::RobotModel> robot = arm.robot;
    a.tool_pose_in_base = [robot](const Eigen::VectorXd& q) { return robot->ToolPose(q); };
    options.arms.push_back(std::move(a));
  }
  options.camera = camera::CameraModelFromCell(cell.config().camera);
  ASSIGN_OR_RETURN(std::unique_ptr<fake::FakeArmBackend> backend, fake::FakeArmBackend::Create(options));
  CellBackends out;
  out.default_world = std::move(backend);
  return out;
}

absl::StatusOr<CellBackends> MakeElephant(const cell::CellModel& cell, const ElephantSettings& settings) {
  elephant::ElephantBackendOptions options;
  for (const cell::CellArm& arm : cell.arms()) {
    const cell::ArmConfig* config = cell.config().FindArm(arm.name);
    elephant::ElephantArmOptions a;
    a.name = arm.name;
    a.joint_names = JointNames(*arm.robot);
    a.base_in_world = arm.base_in_world;
    a.lower_limits_rad = arm.robot->lower_limits();
    a.upper_limits_rad = arm.robot->upper_limits();
    std::shared_ptr<const robot::RobotModel> robot = arm.robot;
    a.tool_pose_in_base = [robot](const Eigen::VectorXd& q) { return robot->ToolPose(q); };
    a.controller.host = config->hardware.host;
    a.controller.port = config->hardware.port;
    a.controller.command_timeout = absl::Seconds(settings.command_timeout_s);
    a.controller.liveness_timeout = absl::Seconds(settings.liveness_timeout_s);
    a.suction_pin = config->hardware.suction_pin;
    if (config->end_effector.is_parallel_gripper()) {
      const cell::ParallelGripperConfig& gripper = config->end_effector.gripper;
      a.tool = elephant::ArmTool::kParallelGripper;
      a.gripper.drive = gripper.interface == cell::GripperInterface::kRs485 ? elephant::GripperDrive::kRs485
                                                                            : elephant::GripperDrive::kToolIo;
      a.gripper.settle = absl::Seconds(gripper.settle_s);
      a.gripper.speed_percent = gripper.speed_percent;
    }
    options.arms.push_back(std::move(a));
  }
  if (settings.wait_command_done) {
    options.completion = elephant::MotionCompletion::kWaitCommandDone;
    options.separate_stop_connection = true;
  }
  options.poll_interval = absl::Seconds(settings.poll_interval_s);
  // The camera named by the cell file. None named: the arms still work (calibration, demonstrations) and
  // Capture says why it has no frame; named but not working: a bad config, start-up fails.
  if (cell.config().camera.driver.type.empty()) {
    options.no_camera_reason = std::string(camera::MakeCamera(cell.config().camera).status().message());
    spdlog::warn("arm gateway: {}", options.no_camera_reason);
  } else {
    ASSIGN_OR_RETURN(std::unique_ptr<camera::Camera> cell_camera, camera::MakeCamera(cell.config().camera));
    options.camera = std::move(cell_camera);
  }
  options.speed.full_scale_joint_speed_rad_per_s = settings.full_scale_speed_deg_per_s * M_PI / 180.0;
  ASSIGN_OR_RETURN(std::unique_ptr<elephant::ElephantBackend> backend, elephant::ElephantBackend::Create(options));
  CellBackends out;
  out.default_world = std::move(backend);
  return out;
}

absl::StatusOr<CellBackends> MakeSim(const cell::CellModel& cell, const SimSettings& settings) {
  sim::SimCellOptions options;
  options.color_noise_stddev = settings.camera_noise_color;
  options.depth_noise_stddev_m = settings.camera_noise_depth_m;
  ASSIGN_OR_RETURN(sim::SimWorldConfig config, sim::SimWorldConfigFromCell(cell.config(), options));
  config.fault_injection.arm = settings.fault_injection_arm;
  config.fault_injection.after_rounds = settings.fault_injection_after_rounds;
  const tasks::Workspace workspace = cell::BoundsOf(cell.config().workspace);
  CellBackends out;
  ASSIGN_OR_RETURN(std::unique_ptr<sim::GatewaySimBackend> world, sim::GatewaySimBackend::Create(config, workspace));
  out.default_world = std::move(world);
  out.factory = std::make_unique<sim::GatewaySimWorldFactory>(std::move(config), workspace);
  return out;
}

}  // namespace

const ArmBackendRegistry& ArmBackends() {
  static const ArmBackendRegistry* const registry = [] {
    auto* backends = new ArmBackendRegistry("arm backend", "backend");
    backends->Register("sim", [](const cell::CellModel& cell, const BackendSettings& settings) {
      return MakeSim(cell, settings.sim);
    });
    backends->Register("elephant", [](const cell::CellModel& cell, const BackendSettings& settings) {
      return MakeElephant(cell, settings.elephant);
    });
    backends->Register("fake",
                       [](const cell::CellModel& cell, const BackendSettings&) { return MakeFake(cell); });
    return backends;
  }();
  return *registry;
}

absl::StatusOr<CellBackends> MakeCellBackends(std::shared_ptr<const cell::CellModel> cell,
                                              const BackendSettings& settings) {
  return ArmBackends().Create(settings.backend, *cell, settings);
}

}  // namespace exs2d::arm_gateway
