#include "services/arm_gateway/backends/elephant/pro630_client.h"

#include <cmath>
#include <memory>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/elephant/pro630_wire.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"

namespace exs2d::arm_gateway::elephant {
namespace {

using ::testing::ElementsAre;
using testing::FakePro630Controller;
using testing::FakePro630Options;
using testing::FaultKind;

Eigen::VectorXd Degrees(std::initializer_list<double> values) {
  Eigen::VectorXd q(values.size());
  int i = 0;
  for (double v : values) q[i++] = DegreesToRadians(v);
  return q;
}

class Pro630ClientTest : public ::testing::Test {
 protected:
  void Start(const FakePro630Options& options = {}) {
    auto controller = FakePro630Controller::Create(options);
    ASSERT_TRUE(controller.ok()) << controller.status();
    controller_ = std::move(*controller);
    Pro630ClientOptions client_options;
    client_options.host = "127.0.0.1";
    client_options.port = controller_->port();
    client_options.command_timeout = absl::Seconds(5);
    client_options_ = client_options;
    auto client = Pro630Client::Create(client_options);
    ASSERT_TRUE(client.ok()) << client.status();
    client_ = std::move(*client);
  }

  std::unique_ptr<Pro630Client> ClientWithTimeout(absl::Duration timeout) {
    Pro630ClientOptions options = client_options_;
    options.command_timeout = timeout;
    return *Pro630Client::Create(options);
  }

  std::unique_ptr<FakePro630Controller> controller_;
  Pro630ClientOptions client_options_;
  std::unique_ptr<Pro630Client> client_;
};

TEST_F(Pro630ClientTest, WireTextOfEveryCommandIsExact) {
  Start();
  ASSERT_TRUE(client_->PowerOn().ok());
  ASSERT_TRUE(client_->StateOn().ok());
  ASSERT_TRUE(client_->StateCheck().ok());
  ASSERT_TRUE(client_->GetAngles().ok());
  ASSERT_TRUE(client_->GetCoords().ok());
  ASSERT_TRUE(client_->SetAngles(Degrees({10.5, -90.0, 0.1234, -90.0, 0.0, -0.0001}), 1500).ok());
  ASSERT_TRUE(client_->WaitCommandDone().ok());
  ASSERT_TRUE(client_->CheckRunning().ok());
  ASSERT_TRUE(client_->TaskStop().ok());
  ASSERT_TRUE(client_->SetDigitalOut(0, true).ok());
  ASSERT_TRUE(client_->SetDigitalOut(17, false).ok());
  EXPECT_THAT(controller_->command_texts(),
              ElementsAre("power_on()", "state_on()", "state_check()", "get_angles()", "get_coords()",
                          "set_angles(10.5,-90.0,0.123,-90.0,0.0,0.0,1500)", "wait_command_done()",
                          "check_running()", "task_stop()", "set_digital_out(0,1)", "set_digital_out(17,0)"));
  // Every request ends with exactly one newline.
  for (const auto& command : controller_->commands()) {
    EXPECT_EQ(command.text.back(), '\n') << command.text;
    EXPECT_EQ(command.text.find('\n'), command.text.size() - 1) << command.text;
  }
  EXPECT_TRUE(controller_->digital_out(0));
  EXPECT_FALSE(controller_->digital_out(17));
}

TEST_F(Pro630ClientTest, ConvertsDegreesAndMillimetresToSi) {
  Start();
  auto joints = client_->GetAngles();
  ASSERT_TRUE(joints.ok()) << joints.status();
  ASSERT_EQ(joints->size(), 6);
  EXPECT_NEAR((*joints)[1], -M_PI / 2, 1e-9);
  EXPECT_NEAR((*joints)[3], -M_PI / 2, 1e-9);
  // Upright flange: (0, 141, 835) mm (reference §2.2).
  auto flange = client_->GetCoords();
  ASSERT_TRUE(flange.ok()) << flange.status();
  EXPECT_TRUE(flange->translation().isApprox(Eigen::Vector3d(0.0, 0.141, 0.835), 1e-6))
      << flange->translation().transpose();
}

TEST_F(Pro630ClientTest, ReadsRepliesSplitIntoManySegments) {
  FakePro630Options options;
  options.reply_segment_bytes = 3;
  Start(options);
  auto joints = client_->GetAngles();
  ASSERT_TRUE(joints.ok()) << joints.status();
  EXPECT_NEAR((*joints)[1], -M_PI / 2, 1e-9);
  EXPECT_TRUE(client_->CheckRunning().ok());
  // Free-text error replies have no end marker; split ones must still arrive whole.
  absl::Status refused = client_->SetAngles(Degrees({0, 100.0, 0, -90, 0, 0}), 500);
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.message()), ::testing::HasSubstr("J2 angle 100.0 is outside [-270, 90]"));
}

TEST_F(Pro630ClientTest, ResyncsPastGarbageAndStaleReplies) {
  Start();
  controller_->InjectFault({"get_angles", FaultKind::kGarbagePrefix,
                            "\x07#!get_coords:[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]check_running:1"});
  auto joints = client_->GetAngles();
  ASSERT_TRUE(joints.ok()) << joints.status();
  EXPECT_NEAR((*joints)[1], -M_PI / 2, 1e-9);
}

TEST_F(Pro630ClientTest, MissingClosingBracketTimesOutThenRecovers) {
  Start();
  auto client = ClientWithTimeout(absl::Milliseconds(200));
  controller_->InjectFault({"get_angles", FaultKind::kTruncateReply, ""});
  auto truncated = client->GetAngles();
  EXPECT_EQ(truncated.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(std::string(truncated.status().message()), ::testing::HasSubstr("partial reply"));
  // The connection was reset so the late bytes cannot pose as the next reply.
  auto next = client->GetAngles();
  ASSERT_TRUE(next.ok()) << next.status();
  EXPECT_EQ(client->connections_opened(), 2);
}

TEST_F(Pro630ClientTest, NoReplyIsDeadlineExceeded) {
  Start();
  auto client = ClientWithTimeout(absl::Milliseconds(100));
  controller_->InjectFault({"check_running", FaultKind::kNoReply, ""});
  EXPECT_EQ(client->CheckRunning().status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(client->CheckRunning().ok());
}

TEST_F(Pro630ClientTest, InvalidSentinelIsAnError) {
  Start();
  controller_->SetPowered(false);
  auto joints = client_->GetAngles();
  EXPECT_EQ(joints.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(joints.status().message()), ::testing::HasSubstr("invalid sentinel"));
  EXPECT_EQ(client_->GetCoords().status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(Pro630ClientTest, ErrorRepliesAndUnexpectedValuesAreErrors) {
  Start();
  controller_->SetEnabled(false);
  EXPECT_EQ(client_->SetAngles(Degrees({0, -90, 0, -90, 0, 0}), 500).code(),
            absl::StatusCode::kFailedPrecondition);
  controller_->InjectFault({"task_stop", FaultKind::kReplaceReply, "task_stop:[busy]"});
  EXPECT_EQ(client_->TaskStop().code(), absl::StatusCode::kFailedPrecondition);
  controller_->InjectFault({"get_angles", FaultKind::kReplaceReply, "get_angles:[1, 2, x]"});
  EXPECT_EQ(client_->GetAngles().status().code(), absl::StatusCode::kDataLoss);
  controller_->InjectFault({"state_check", FaultKind::kReplaceReply, "state_check:7"});
  EXPECT_EQ(client_->StateCheck().status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(Pro630ClientTest, ReconnectsWhenTheControllerDropsTheConnection) {
  Start();
  ASSERT_TRUE(client_->StateCheck().ok());
  controller_->InjectFault({"get_angles", FaultKind::kDropConnection, ""});
  auto joints = client_->GetAngles();
  ASSERT_TRUE(joints.ok()) << joints.status();
  EXPECT_EQ(controller_->connections_accepted(), 2);
  EXPECT_THAT(controller_->command_texts(), ElementsAre("state_check()", "get_angles()", "get_angles()"));

  // A drop while idle is noticed before the next request.
  controller_->DropAllConnections();
  EXPECT_TRUE(client_->CheckRunning().ok());
  EXPECT_EQ(controller_->connections_accepted(), 3);
}

TEST_F(Pro630ClientTest, UnreachableControllerIsUnavailable) {
  int closed_port = 0;
  {
    auto controller = FakePro630Controller::Create();
    ASSERT_TRUE(controller.ok());
    closed_port = (*controller)->port();
  }
  Pro630ClientOptions options;
  options.host = "127.0.0.1";
  options.port = closed_port;
  auto client = Pro630Client::Create(options);
  ASSERT_TRUE(client.ok());
  EXPECT_EQ((*client)->StateCheck().status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(Pro630ClientTest, WaitCommandDoneReturnsWhenTheMoveEnds) {
  FakePro630Options options;
  options.time_scale = 20.0;
  Start(options);
  ASSERT_TRUE(client_->SetAngles(Degrees({10, -90, 0, -90, 0, 0}), 2000).ok());
  ASSERT_TRUE(client_->WaitCommandDone().ok());
  EXPECT_FALSE(controller_->running());
  const auto motions = controller_->motions();
  ASSERT_EQ(motions.size(), 1u);
  EXPECT_FALSE(motions[0].stopped);
  EXPECT_NEAR(controller_->angles_deg()[0], 10.0, 1e-9);
}

TEST_F(Pro630ClientTest, RejectsBadOptionsAndArguments) {
  Pro630ClientOptions options;
  EXPECT_EQ(Pro630Client::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options.host = "127.0.0.1";
  options.port = 70000;
  EXPECT_EQ(Pro630Client::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options.port = 5001;
  options.command_timeout = absl::ZeroDuration();
  EXPECT_EQ(Pro630Client::Create(options).status().code(), absl::StatusCode::kInvalidArgument);

  Start();
  EXPECT_EQ(client_->SetAngles(Eigen::VectorXd::Zero(5), 100).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(client_->SetAngles(Eigen::VectorXd::Zero(6), 0).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(client_->SetAngles(Eigen::VectorXd::Constant(6, std::nan("")), 10).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(client_->SetDigitalOut(64, true).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(controller_->commands().empty());
}

}  // namespace
}  // namespace exs2d::arm_gateway::elephant
