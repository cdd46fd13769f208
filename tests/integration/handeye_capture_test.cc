// Hand-eye calibration with the arm moved by the gateway (issue 15 point 2): the real arm gateway binary on
// `backend: elephant`, its left arm played by a fake Pro 630 controller speaking the real TCP protocol and
// its camera by the `replay` driver. The replayed session holds, for each calibration pose, a ChArUco board
// rendered where the lab cell's forward kinematics puts the tool at each of eight poses, seen by the cell
// file's camera. The capture (tools/calibrate/handeye_capture.h) moves the arm through the poses with
// ExecuteRound, reads the tool pose and a frame at each, and `exs2d_calibrate handeye` on what it wrote
// recovers the cell file's camera pose within 2 mm / 0.2 deg. Bad poses are refused before the arm moves; the
// gateway's refusals name the pose.
#include "tools/calibrate/handeye_capture.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "gmock/gmock.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"
#include "services/arm_gateway/camera/camera_registry.h"
#include "services/arm_gateway/camera/session_folder.h"
#include "tests/integration/lab_cell.h"
#include "tests/integration/service_stack.h"
#include "tests/support/service_process.h"
#include "tools/calibrate/camera_calibration.h"
#include "tools/calibrate/charuco_board.h"
#include "yaml-cpp/yaml.h"

namespace exs2d::integration {
namespace {

namespace fake = ::exs2d::arm_gateway::elephant::testing;
using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d Pose(double x, double y, double z, const Eigen::Matrix3d& rotation) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  pose.linear() = rotation;
  return pose;
}

// The tool pointing down, tilted about world x and y and turned about world z.
Eigen::Matrix3d Down(double tilt_x_deg, double tilt_y_deg, double yaw_deg) {
  return (Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(tilt_y_deg * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(M_PI + tilt_x_deg * kDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

class HandEyeCaptureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::path(::testing::TempDir()) / absl::StrCat("exs2d_handeye_", getpid());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
    absl::StatusOr<cell::CellConfig> config =
        cell::LoadCellConfigFile(testing::SourcePath("deploy/cells/pro630_lab.yaml"));
    ASSERT_TRUE(config.ok()) << config.status();
    config_ = *config;
    absl::StatusOr<std::unique_ptr<cell::CellModel>> cell = cell::CellModel::Create(config_);
    ASSERT_TRUE(cell.ok()) << cell.status();
    cell_ = std::move(*cell);
    camera_ = arm_gateway::camera::CameraModelFromCell(config_.camera);

    // The board across the tool, centred on it, printed side up while the tool points down.
    // The default board: 7 x 5 squares of 4 cm, 24 inner corners.
    board_on_tool_ = Pose(-0.14, -0.10, 0.01, Eigen::Matrix3d::Identity());
    ChoosePoses();
    RecordSession();
    // No loop: one frame per Capture, so a capture out of step would run out of frames.
    FakeLabCellOptions lab_options;
    lab_options.folder = folder_;
    lab_options.session = folder_ / "session";
    lab_options.loop_replay = false;
    absl::StatusOr<std::unique_ptr<FakeLabCell>> lab = FakeLabCell::Start(lab_options);
    ASSERT_TRUE(lab.ok()) << lab.status();
    lab_ = std::move(*lab);
    ServiceStackOptions options;
    options.arm_backend = "elephant";
    options.grounding_replicas = 0;
    options.start_coordinator = false;
    options.start_subtask_generator = false;
    options.start_orchestrator = false;
    options.arm_gateway_env = {absl::StrCat("EXS2D_ARM_GATEWAY_CELL=", lab_->cell_path()),
                               "EXS2D_ARM_GATEWAY_ELEPHANT_POLL_INTERVAL_S=0.005"};
    absl::StatusOr<std::unique_ptr<ServiceStack>> stack = ServiceStack::Start(options);
    ASSERT_TRUE(stack.ok()) << stack.status();
    stack_ = std::move(*stack);
  }

  const cell::CellArm& Left() const { return *cell_->FindArm("left").value(); }

  // Eight tool poses in the camera's view, tilted up to 14 deg about x and y and turned up to 80 deg about z;
  // joints by the cell's IK.
  void ChoosePoses() {
    const double tools[][6] = {{0.30, 0.12, 0.35, 0, 0, 0},     {0.32, 0.15, 0.40, -12, 8, 20},
                               {0.28, 0.10, 0.32, 12, -8, -25}, {0.34, 0.12, 0.37, -6, 14, 50},
                               {0.26, 0.14, 0.34, 8, -14, -50}, {0.30, 0.08, 0.42, -10, -6, 80},
                               {0.31, 0.13, 0.33, 12, 12, -80}, {0.29, 0.11, 0.38, 14, 4, 15}};
    Eigen::VectorXd seed = Left().park_joints;
    for (const auto& t : tools) {
      const Eigen::Isometry3d tool = Pose(t[0], t[1], t[2], Down(t[3], t[4], t[5]));
      absl::StatusOr<Eigen::VectorXd> q = Left().SolveIkInWorld(tool, seed);
      ASSERT_TRUE(q.ok()) << "no IK for the tool at " << tool.translation().transpose() << ": " << q.status();
      poses_.push_back(*q);
      seed = *q;
    }
  }

  // What the camera sees at each pose: the board where the forward kinematics puts the tool.
  void RecordSession() {
    absl::StatusOr<calibrate::CharucoBoard> board = calibrate::CharucoBoard::Create(board_spec_);
    ASSERT_TRUE(board.ok()) << board.status();
    auto writer = arm_gateway::camera::SessionWriter::Create((folder_ / "session").string());
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (const Eigen::VectorXd& q : poses_) {
      const Eigen::Isometry3d board_in_camera =
          camera_.pose_world.inverse() * Left().ToolPoseInWorld(q) * board_on_tool_;
      absl::StatusOr<cv::Mat> gray = board->Render(
          K(), cv::Size(camera_.intrinsics.width_px, camera_.intrinsics.height_px), board_in_camera);
      ASSERT_TRUE(gray.ok()) << gray.status();
      arm_gateway::CapturedFrame frame;
      SetCamera(camera_, &frame);
      cv::cvtColor(*gray, frame.color_rgb8, cv::COLOR_GRAY2RGB);
      frame.depth_m =
          cv::Mat(camera_.intrinsics.height_px, camera_.intrinsics.width_px, CV_32FC1, cv::Scalar(0.5f));
      ASSERT_TRUE((*writer)->Append(frame).ok());
    }
  }

  cv::Mat K() const {
    return (cv::Mat_<double>(3, 3) << camera_.intrinsics.fx_px, 0.0, camera_.intrinsics.cx_px, 0.0,
            camera_.intrinsics.fy_px, camera_.intrinsics.cy_px, 0.0, 0.0, 1.0);
  }

  arm::v1::ArmGatewayService::Stub& Gateway() const { return *stack_->arm_gateway(); }

  calibrate::HandEyeCaptureOptions Options() const {
    calibrate::HandEyeCaptureOptions options;
    options.arm = "left";
    options.joint_speed_rad_per_s = 1.0;
    options.settle = absl::Milliseconds(50);
    return options;
  }

  int CountSetAngles() const {
    int count = 0;
    for (const fake::RecordedCommand& command : lab_->controller(0).commands())
      count += command.name == "set_angles";
    return count;
  }

  std::filesystem::path folder_;
  cell::CellConfig config_;
  std::unique_ptr<cell::CellModel> cell_;
  arm_gateway::CameraModel camera_;
  calibrate::CharucoBoardSpec board_spec_;
  Eigen::Isometry3d board_on_tool_;
  std::vector<Eigen::VectorXd> poses_;
  std::unique_ptr<FakeLabCell> lab_;
  std::unique_ptr<ServiceStack> stack_;
};

TEST_F(HandEyeCaptureTest, TheArmMovedByTheGatewayGivesTheCameraInTheCell) {
  absl::StatusOr<std::vector<calibrate::HandEyeView>> views =
      calibrate::CaptureHandEyeViews(Gateway(), Options(), poses_);
  ASSERT_TRUE(views.ok()) << views.status() << "\n" << stack_->LogTails();
  ASSERT_EQ(views->size(), poses_.size());
  EXPECT_GE(CountSetAngles(), static_cast<int>(poses_.size())) << "every move reached the controller";
  for (size_t i = 0; i < views->size(); ++i) {
    EXPECT_LT(((*views)[i].joints_rad - poses_[i]).cwiseAbs().maxCoeff(), calibrate::kReachedToleranceRad);
    EXPECT_LT(
        ((*views)[i].tool_in_world.translation() - Left().ToolPoseInWorld(poses_[i]).translation()).norm(),
        1e-3);
  }
  ASSERT_TRUE(calibrate::WriteHandEyeViews((folder_ / "views").string(), *views).ok());

  // The command a lab runs next, on what capture wrote.
  const std::string intrinsics = (folder_ / "intrinsics.yaml").string();
  std::ofstream(intrinsics) << "width_px: " << camera_.intrinsics.width_px
                            << "\nheight_px: " << camera_.intrinsics.height_px
                            << "\nfx_px: " << camera_.intrinsics.fx_px
                            << "\nfy_px: " << camera_.intrinsics.fy_px
                            << "\ncx_px: " << camera_.intrinsics.cx_px
                            << "\ncy_px: " << camera_.intrinsics.cy_px << "\n";
  const std::string block = (folder_ / "camera_block.yaml").string();
  const std::string handeye =
      absl::StrCat(testing::BinaryPath("exs2d_calibrate"), " handeye --intrinsics=", intrinsics,
                   " --views=", (folder_ / "views" / "views.yaml").string(), " --out=", block);
  ASSERT_EQ(std::system((handeye + " > /dev/null").c_str()), 0) << handeye;
  const YAML::Node written = YAML::LoadFile(block)["camera"];
  const std::vector<double> p = written["position_m"].as<std::vector<double>>();
  const std::vector<double> q = written["quaternion_wxyz"].as<std::vector<double>>();
  const Eigen::Vector3d position(p[0], p[1], p[2]);
  const Eigen::Quaterniond orientation(q[0], q[1], q[2], q[3]);
  const Eigen::Isometry3d& truth = camera_.pose_world;
  std::printf("camera recovered within %.3f mm / %.4f deg\n", 1e3 * (position - truth.translation()).norm(),
              Eigen::AngleAxisd(orientation.toRotationMatrix().transpose() * truth.linear()).angle() / kDeg);
  EXPECT_LT((position - truth.translation()).norm(), 0.002) << "recovered " << position.transpose();
  EXPECT_LT(Eigen::AngleAxisd(orientation.toRotationMatrix().transpose() * truth.linear()).angle(),
            0.2 * kDeg);

  // --cell writes it into the cell file in place: the copy of the lab cell loads with the recovered camera
  // and keeps its replay driver. A file it cannot update is left as it was (exit 1).
  const std::filesystem::path cell = folder_ / "calibrated_cell.yaml";
  std::filesystem::copy_file(lab_->cell_path(), cell, std::filesystem::copy_options::overwrite_existing);
  ASSERT_EQ(std::system((handeye + " --cell=" + cell.string() + " > /dev/null").c_str()), 0) << handeye;
  absl::StatusOr<cell::CellConfig> calibrated = cell::LoadCellConfigFile(cell.string());
  ASSERT_TRUE(calibrated.ok()) << calibrated.status();
  EXPECT_LT((calibrated->camera.position_m - position).norm(), 1e-6) << "the block's pose, in the cell file";
  EXPECT_EQ(calibrated->camera.driver.type, "replay") << "the driver block is kept";
  const std::filesystem::path flow = folder_ / "flow_cell.yaml";
  std::ofstream(flow) << "name: flow\ncamera: {position_m: [0, 0, 1]}\n";
  EXPECT_EQ(WEXITSTATUS(std::system((handeye + " --cell=" + flow.string() + " > /dev/null 2>&1").c_str())),
            1);
  std::ifstream flow_in(flow);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(flow_in)), std::istreambuf_iterator<char>()),
            "name: flow\ncamera: {position_m: [0, 0, 1]}\n");

  // Tool poses in the cell give the camera in the cell: a base pose as well is refused (exit 2).
  EXPECT_EQ(
      WEXITSTATUS(std::system((handeye + " --base_in_world=0,0.25,0,0 2> /dev/null > /dev/null").c_str())),
      2);
}

TEST_F(HandEyeCaptureTest, BadPosesAreRefusedBeforeTheArmMovesAndTheGatewaysRefusalNamesThePose) {
  std::vector<Eigen::VectorXd> poses = poses_;
  poses[2] = Eigen::VectorXd::Constant(6, std::nan(""));
  absl::StatusOr<std::vector<calibrate::HandEyeView>> refused =
      calibrate::CaptureHandEyeViews(Gateway(), Options(), poses);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("poses[2]"));
  refused = calibrate::CaptureHandEyeViews(Gateway(), Options(), {poses_[0], poses_[1]});
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("3 to 64 joint poses"));
  EXPECT_EQ(CountSetAngles(), 0) << "nothing moved";

  calibrate::HandEyeCaptureOptions options = Options();
  options.arm = "middle";
  refused = calibrate::CaptureHandEyeViews(Gateway(), options, poses_);
  EXPECT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("pose 0: GetArmState"));

  // Five joints for a six-joint arm, then a pose beyond joint 2's limit, which the gateway's check refuses.
  poses = poses_;
  poses[0] = poses_[0].head(5);
  refused = calibrate::CaptureHandEyeViews(Gateway(), Options(), poses);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("poses[0] has 5 joints"));
  poses = poses_;
  poses[0][1] = 10.0;
  refused = calibrate::CaptureHandEyeViews(Gateway(), Options(), poses);
  EXPECT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("pose 0: ExecuteRound"));
  EXPECT_EQ(CountSetAngles(), 0) << "the refused move never reached the controller";
}

// What exs2d_calibrate capture prints and exits with for these flags (the gateway address is never dialled:
// the flags are refused first).
std::pair<int, std::string> RunCapture(const std::string& flags) {
  const std::string command =
      absl::StrCat(testing::BinaryPath("exs2d_calibrate"), " capture --gateway=127.0.0.1:1 --arm=left",
                   " --poses=/nonexistent/poses.yaml --views_dir=/nonexistent/views ", flags, " 2>&1");
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  char buffer[512];
  while (pipe != nullptr && std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = pipe == nullptr ? -1 : pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

TEST(CalibrateCaptureFlagsTest, ASpeedOrSettleOutOfRangeIsRefusedInTheFlagsOwnUnits) {
  auto [code, output] = RunCapture("--joint_speed_deg_s=90");
  EXPECT_EQ(code, 2) << output;
  EXPECT_THAT(output, HasSubstr("--joint_speed_deg_s must be in (0, 57.3] deg/s, got 90"));
  std::tie(code, output) = RunCapture("--joint_speed_deg_s=0");
  EXPECT_EQ(code, 2) << output;
  EXPECT_THAT(output, HasSubstr("--joint_speed_deg_s"));
  std::tie(code, output) = RunCapture("--settle_s=-1");
  EXPECT_EQ(code, 2) << output;
  EXPECT_THAT(output, HasSubstr("--settle_s must be in [0, 10] s, got -1"));
  // In range, the next check speaks: the poses file.
  std::tie(code, output) = RunCapture("--joint_speed_deg_s=57");
  EXPECT_EQ(code, 2) << output;
  EXPECT_THAT(output, HasSubstr("--poses"));
}

}  // namespace
}  // namespace exs2d::integration
