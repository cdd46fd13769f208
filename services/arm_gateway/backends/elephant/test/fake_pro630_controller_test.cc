// The fake controller is a test fixture, but tests of the backend are only as good as its parsing: these
// tests drive it with raw bytes.
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include "gtest/gtest.h"

namespace exs2d::arm_gateway::elephant::testing {
namespace {

class RawClient {
 public:
  explicit RawClient(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = htons(static_cast<uint16_t>(port));
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~RawClient() { ::close(fd_); }
  bool connected() const { return connected_; }

  // Sends `request` and reads until `expected_size` bytes arrived or 2 s passed.
  std::string Exchange(const std::string& request, size_t expected_size) {
    ::send(fd_, request.data(), request.size(), MSG_NOSIGNAL);
    std::string reply;
    char buffer[1024];
    while (reply.size() < expected_size) {
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, 2000) <= 0) break;
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (n <= 0) break;
      reply.append(buffer, static_cast<size_t>(n));
    }
    return reply;
  }
  std::string Exchange(const std::string& request, const std::string& expected) {
    return Exchange(request, expected.size());
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

class FakePro630ControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto controller = FakePro630Controller::Create();
    ASSERT_TRUE(controller.ok()) << controller.status();
    controller_ = std::move(*controller);
    client_ = std::make_unique<RawClient>(controller_->port());
    ASSERT_TRUE(client_->connected());
  }

  void ExpectReply(const std::string& request, const std::string& reply) {
    EXPECT_EQ(client_->Exchange(request, reply), reply) << "request: " << request;
  }

  std::unique_ptr<FakePro630Controller> controller_;
  std::unique_ptr<RawClient> client_;
};

TEST_F(FakePro630ControllerTest, RepliesWithoutTerminatorWithOrWithoutRequestNewline) {
  ExpectReply("state_check()\n", "state_check:1");
  ExpectReply("get_angles()", "get_angles:[0.0, -90.0, 0.0, -90.0, 0.0, 0.0]");
  ExpectReply("check_running()\r\n", "check_running:0");
  EXPECT_EQ(controller_->commands().size(), 3u);
  EXPECT_EQ(controller_->commands()[0].text, "state_check()\n");
  EXPECT_EQ(controller_->commands()[1].text, "get_angles()");
}

TEST_F(FakePro630ControllerTest, RejectsMalformedRequests) {
  ExpectReply("hello\n", "error:malformed request");
  ExpectReply("get_angles(\n", "error:malformed request");
  ExpectReply("fly_away()\n", "fly_away:error unknown command");
  ExpectReply("set_angles(1,2,3)\n", "set_angles:error expected 7 arguments, got 3");
  ExpectReply("set_angles(0,-90,abc,-90,0,0,500)\n", "set_angles:error argument 3 ('abc') is not a number");
  ExpectReply("get_angles(1)\n", "get_angles:error expected 0 arguments, got 1");
  ExpectReply("set_angles(0,-90,0,-90,0,175,500)\n", "set_angles:error J6 angle 175 is outside [-174, 174]");
  ExpectReply("set_angles(0,-90,0,-90,0,0,2001)\n", "set_angles:error speed 2001 is outside 1..2000");
  ExpectReply("set_angles(0,-90,0,-90,0,0,0)\n", "set_angles:error speed 0 is outside 1..2000");
  ExpectReply("set_digital_out(64,1)\n", "set_digital_out:error pin 64 is outside 0..63");
  ExpectReply("set_digital_out(3,2)\n", "set_digital_out:error signal 2 must be 0 or 1");
  EXPECT_TRUE(controller_->motions().empty());
}

TEST_F(FakePro630ControllerTest, PowerAndEnableState) {
  controller_->SetPowered(false);
  ExpectReply("get_angles()\n", "get_angles:[-1.0, -2.0, -3.0, -4.0, -1.0, -1.0]");
  ExpectReply("get_coords()\n", "get_coords:[-1.0, -2.0, -3.0, -4.0, -1.0, -1.0]");
  ExpectReply("state_check()\n", "state_check:0");
  ExpectReply("state_on()\n", "state_on:error robot is not powered, run power_on() first");
  ExpectReply("power_on()\n", "power_on:[ok]");
  ExpectReply("set_angles(0,-90,0,-90,0,0,500)\n",
              "set_angles:error robot is not enabled, run state_on() first");
  ExpectReply("state_on()\n", "state_on:[ok]");
  ExpectReply("state_check()\n", "state_check:1");
}

TEST_F(FakePro630ControllerTest, MotionRunsUntilStopped) {
  // 90 deg at speed 1: about 28 minutes, so it is certainly running when task_stop arrives.
  ExpectReply("set_angles(90,-90,0,-90,0,0,1)\n", "set_angles:[ok]");
  ExpectReply("check_running()\n", "check_running:1");
  ExpectReply("task_stop()\n", "task_stop:[ok]");
  ExpectReply("check_running()\n", "check_running:0");
  const auto motions = controller_->motions();
  ASSERT_EQ(motions.size(), 1u);
  EXPECT_TRUE(motions[0].stopped);
  EXPECT_LT(motions[0].end, motions[0].planned_end);
  EXPECT_LT(controller_->angles_deg()[0], 90.0);
}

TEST_F(FakePro630ControllerTest, DigitalOutputs) {
  ExpectReply("set_digital_out(0,1)\n", "set_digital_out:[ok]");
  EXPECT_TRUE(controller_->digital_out(0));
  ExpectReply("get_digital_out(0)\n", "get_digital_out:1");
  ExpectReply("set_digital_out(0,0)\n", "set_digital_out:[ok]");
  EXPECT_FALSE(controller_->digital_out(0));
}

// Reference §1.6, IO mode: tool outputs 16 (close) and 17 (open); set_gripper_state belongs to 485 mode.
TEST_F(FakePro630ControllerTest, AdaptiveGripperInIoModeFollowsTheToolOutputs) {
  EXPECT_EQ(controller_->gripper_jaw(), GripperJaw::kUnknown);
  ExpectReply("set_digital_out(17,0)\n", "set_digital_out:[ok]");
  ExpectReply("set_digital_out(16,1)\n", "set_digital_out:[ok]");
  EXPECT_EQ(controller_->gripper_jaw(), GripperJaw::kClosing);
  ExpectReply("set_angles(0,-90,0,-90,0,0,500)\n",
              "set_angles:[ok]");  // moving the arm while the jaws travel
  EXPECT_EQ(controller_->moves_during_gripper_travel(), 1);
  ExpectReply("set_digital_out(17,1)\n", "set_digital_out:[ok]");  // both pins on
  EXPECT_EQ(controller_->gripper_pin_conflicts(), 1);
  ExpectReply(
      "set_gripper_state(1,50)\n",
      "set_gripper_state:error gripper is in IO mode (set_gripper_mode(0) and a power cycle for 485)");
}

TEST(FakePro630GripperTest, In485ModeSetGripperStateDrivesTheJawsAndMalformedFramesAreRefused) {
  FakePro630Options options;
  options.gripper_mode = FakeGripperMode::kRs485;
  options.gripper_travel_s = 0.05;
  auto controller = FakePro630Controller::Create(options);
  ASSERT_TRUE(controller.ok()) << controller.status();
  RawClient client((*controller)->port());
  ASSERT_TRUE(client.connected());
  auto expect = [&](const std::string& request, const std::string& reply) {
    EXPECT_EQ(client.Exchange(request, reply), reply) << "request: " << request;
  };
  expect("set_gripper_state(1)\n", "set_gripper_state:error expected 2 arguments, got 1");
  expect("set_gripper_state(2,50)\n", "set_gripper_state:error state 2 must be 0 (open) or 1 (close)");
  expect("set_gripper_state(1,0)\n", "set_gripper_state:error speed 0 is outside 1..100");
  expect("set_gripper_state(1,101)\n", "set_gripper_state:error speed 101 is outside 1..100");
  expect("set_gripper_state(1.0,50)\n", "set_gripper_state:error expected integers, got '1.0', '50'");
  expect("set_gripper_state(x,50)\n", "set_gripper_state:error argument 1 ('x') is not a number");
  EXPECT_EQ((*controller)->gripper_jaw(), GripperJaw::kUnknown);
  expect("set_gripper_state(1,50)\n", "set_gripper_state:[ok]");
  EXPECT_EQ((*controller)->gripper_jaw(), GripperJaw::kClosing);
  // Tool outputs do not drive a gripper in 485 mode.
  expect("set_digital_out(17,1)\n", "set_digital_out:[ok]");
  EXPECT_EQ((*controller)->gripper_jaw(), GripperJaw::kClosing);
  absl::SleepFor(absl::Milliseconds(80));  // Past the 50 ms travel (the fake's own clock, not a test sync).
  EXPECT_EQ((*controller)->gripper_jaw(), GripperJaw::kClosed);
  expect("set_gripper_state(0,50)\n", "set_gripper_state:[ok]");
  EXPECT_EQ((*controller)->gripper_jaw(), GripperJaw::kOpening);
}

TEST(FakePro630KinematicsTest, MatchesTheReferencePoses) {
  // Reference §2.2: upright [0,-90,0,-90,0,0] -> (0, 141, 835) mm; all-zero -> (535, 141, 110) mm.
  const Joints6Deg upright = FakePro630Controller::ForwardKinematicsMmDeg({0, -90, 0, -90, 0, 0});
  EXPECT_NEAR(upright[0], 0.0, 1e-6);
  EXPECT_NEAR(upright[1], 141.0, 1e-6);
  EXPECT_NEAR(upright[2], 835.0, 1e-6);
  const Joints6Deg zero = FakePro630Controller::ForwardKinematicsMmDeg({0, 0, 0, 0, 0, 0});
  EXPECT_NEAR(zero[0], 535.0, 1e-6);
  EXPECT_NEAR(zero[1], 141.0, 1e-6);
  EXPECT_NEAR(zero[2], 110.0, 1e-6);
  // ArmCtl's Pro600 HOME [0,-90,90,-90,-90,0] -> [361, 88, 421, 180, 0, 90] (tool pointing down).
  const Joints6Deg home = FakePro630Controller::ForwardKinematicsMmDeg({0, -90, 90, -90, -90, 0});
  EXPECT_NEAR(home[0], 361.0, 1.0);
  EXPECT_NEAR(home[1], 88.0, 1.0);
  EXPECT_NEAR(home[2], 421.0, 1.0);
}

}  // namespace
}  // namespace exs2d::arm_gateway::elephant::testing
