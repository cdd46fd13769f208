// The kinesthetic recorder against a fake Pro 630 controller (the real wire protocol; the test moves the arm "by
// hand" while free-drive is on) and the replay camera, writing the learned-agent dataset (common/demos).
#include "tools/kinesthetic/kinesthetic_recorder.h"

#include <filesystem>

#include <unistd.h>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_dataset.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"
#include "services/arm_gateway/camera/replay_camera.h"
#include "services/arm_gateway/camera/session_folder.h"

namespace exs2d::kinesthetic {
namespace {

namespace fake = arm_gateway::elephant::testing;
using ::testing::Contains;
using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

// A stand-in FK: the tool 0.1 m along the base x axis turned by joint 1 (the test checks the recorder uses it).
Eigen::Isometry3d ToolInBase(const Eigen::VectorXd& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = pose.linear() * Eigen::Vector3d(0.1, 0.0, 0.0) + Eigen::Vector3d(0, 0, 0.05 * q[1]);
  return pose;
}

class KinestheticRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::path(::testing::TempDir()) / absl::StrCat("exs2d_kinesthetic_", getpid());
    std::filesystem::remove_all(root_);
    arm_gateway::CameraModel model;
    model.intrinsics = {32, 24, 30.0, 30.0, 16.0, 12.0, 0.1, 2.0};
    {
      auto writer = arm_gateway::camera::SessionWriter::Create((root_ / "session").string());
      ASSERT_TRUE(writer.ok());
      arm_gateway::CapturedFrame frame;
      SetCamera(model, &frame);
      frame.color_rgb8 = cv::Mat(24, 32, CV_8UC3, cv::Scalar(10, 200, 30));
      frame.depth_m = cv::Mat(24, 32, CV_32FC1, cv::Scalar(0.85f));
      ASSERT_TRUE((*writer)->Append(frame).ok());
    }
    model.pose_world.translation() = Eigen::Vector3d(0.3, 0.0, 0.9);
    auto replay = arm_gateway::camera::ReplayCamera::Create((root_ / "session").string(), true, model);
    ASSERT_TRUE(replay.ok()) << replay.status();
    camera_ = std::move(*replay);
    auto controller = fake::FakePro630Controller::Create();
    ASSERT_TRUE(controller.ok());
    controller_ = std::move(*controller);
    arm_gateway::elephant::Pro630ClientOptions client_options;
    client_options.host = "127.0.0.1";
    client_options.port = controller_->port();
    auto client = arm_gateway::elephant::Pro630Client::Create(client_options);
    ASSERT_TRUE(client.ok());
    client_ = std::move(*client);
    demos::DatasetInfo info;
    info.source = demos::DemoSource::kKinesthetic;
    info.families = {"blocks-in-bowls"};
    info.created_by = "kinesthetic_recorder_test";
    auto writer = demos::DemoWriter::Create((root_ / "dataset").string(), info);
    ASSERT_TRUE(writer.ok()) << writer.status();
    writer_ = std::move(*writer);
    options_.cell_id = "pro630_lab";
    options_.base_in_world.translation() = Eigen::Vector3d(0.0, 0.25, 0.0);
    options_.tool_pose_in_base = ToolInBase;
    options_.workspace = {0.14, 0.49, -0.45, 0.45, 0.0, 0.28};
  }

  std::filesystem::path root_;
  std::unique_ptr<arm_gateway::camera::ReplayCamera> camera_;
  std::unique_ptr<fake::FakePro630Controller> controller_;
  std::unique_ptr<arm_gateway::elephant::Pro630Client> client_;
  std::unique_ptr<demos::DemoWriter> writer_;
  KinestheticRecorderOptions options_;
};

TEST_F(KinestheticRecorderTest, GuidedPickAndPlaceBecomeADatasetStep) {
  auto recorder = KinestheticRecorder::Create(options_, client_.get(), camera_.get(), writer_.get());
  ASSERT_TRUE(recorder.ok()) << recorder.status();
  // The arm cannot be moved by hand until free-drive is on.
  EXPECT_EQ(controller_->MoveByHand({30, 0, 0, 0, 0, 0}).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*recorder)->BeginEpisode("kin_000", "blocks-in-bowls", "put the red block in the red bowl").ok());
  EXPECT_TRUE(controller_->free_move());

  ASSERT_TRUE(controller_->MoveByHand({30, 0, 0, 0, 0, 0}).ok());
  domain::ObjectRef block{"red_block", domain::ObjectCategory::kBlock, "red", "", "red block"};
  ASSERT_TRUE((*recorder)->MarkPick(block, "put the red block in the red bowl").ok());
  ASSERT_TRUE(controller_->MoveByHand({-45, 0, 0, 0, 0, 0}).ok());
  domain::ObjectRef bowl{"red_bowl", domain::ObjectCategory::kBowl, "red", "", "red bowl"};
  ASSERT_TRUE((*recorder)->MarkPlace(bowl).ok());
  EXPECT_EQ((*recorder)->MarkPlace(bowl).code(), absl::StatusCode::kFailedPrecondition) << "a place needs a pick";
  ASSERT_TRUE((*recorder)->EndEpisode().ok());
  EXPECT_FALSE(controller_->free_move()) << "free-drive is turned off at the end";
  EXPECT_THAT(controller_->command_texts(), Contains("set_free_move(1)"));
  EXPECT_THAT(controller_->command_texts(), Contains("set_free_move(0)"));
  ASSERT_TRUE(writer_->Close().ok());

  absl::StatusOr<demos::DemoDataset> dataset = demos::DemoDataset::Open((root_ / "dataset").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  absl::StatusOr<demos::DemoEpisode> episode = dataset->ReadEpisode(0);
  ASSERT_TRUE(episode.ok()) << episode.status();
  ASSERT_EQ(episode->steps.size(), 1u);
  const demos::DemoStep& step = episode->steps[0];
  EXPECT_EQ(step.pick.object_id, "red_block");
  EXPECT_EQ(step.place.object_id, "red_bowl");
  // FK of the hand-moved joints, in the world (base at y = 0.25).
  EXPECT_NEAR(step.pick.position_m.x(), 0.1 * std::cos(30 * kDeg), 1e-6);
  EXPECT_NEAR(step.pick.position_m.y(), 0.25 + 0.1 * std::sin(30 * kDeg), 1e-6);
  EXPECT_NEAR(step.pick.yaw_rad, 30 * kDeg, 1e-6);
  EXPECT_NEAR(step.place.yaw_rad, -45 * kDeg, 1e-6);
  EXPECT_EQ(step.observation.color_rgb8.at<cv::Vec3b>(3, 3), cv::Vec3b(10, 200, 30)) << "the replayed frame";
  EXPECT_NEAR(step.observation.depth_m.at<float>(3, 3), 0.85f, 1e-4);
  EXPECT_EQ(episode->header.instruction, "put the red block in the red bowl");
}

TEST_F(KinestheticRecorderTest, OutOfOrderAndCameraFailuresAreClear) {
  auto recorder = KinestheticRecorder::Create(options_, client_.get(), camera_.get(), writer_.get());
  ASSERT_TRUE(recorder.ok());
  domain::ObjectRef block{"b", domain::ObjectCategory::kBlock, "", "", ""};
  EXPECT_EQ((*recorder)->MarkPick(block, "x").code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*recorder)->EndEpisode().code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*recorder)->BeginEpisode("kin_001", "f", "i").ok());
  controller_->SetResponsiveness(fake::Responsiveness::kDisconnected);
  EXPECT_EQ((*recorder)->MarkPick(block, "x").code(), absl::StatusCode::kUnavailable);
  controller_->SetResponsiveness(fake::Responsiveness::kNormal);
  EXPECT_TRUE((*recorder)->EndEpisode().ok()) << "an episode without a complete step writes nothing";
  EXPECT_FALSE(controller_->free_move());
  EXPECT_EQ(KinestheticRecorder::Create(options_, client_.get(), nullptr, writer_.get()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::kinesthetic
