// The gateway service over a real sim world: a dropped execute stream stops the arms; a trajectory through the
// other arm is refused before anything moves; e-stop latches until ResetFault.
#include "services/arm_gateway/arm_gateway_service.h"

#include <grpcpp/grpcpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "common/cell/cell_config.h"
#include "services/arm_gateway/backend_factory.h"

namespace exs2d::arm_gateway {
namespace {

using ::testing::HasSubstr;

class ArmGatewayServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
    ASSERT_TRUE(config.ok()) << config.status();
    auto model = cell::CellModel::Create(*config);
    ASSERT_TRUE(model.ok()) << model.status();
    cell_ = std::move(*model);
    auto validator = TrajectoryValidator::Create(cell_);
    ASSERT_TRUE(validator.ok());
    BackendSettings settings;
    settings.backend = "sim";
    auto backends = MakeCellBackends(cell_, settings);
    ASSERT_TRUE(backends.ok()) << backends.status();
    service_ = std::make_unique<ArmGatewayServiceImpl>(cell_, std::move(backends->default_world),
                                                       std::move(backends->factory), std::move(*validator),
                                                       GatewayOptions());
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    stub_ = arm::v1::ArmGatewayService::NewStub(
        grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override { server_->Shutdown(); }

  common::v1::ArmState Arm(const std::string& name) {
    grpc::ClientContext context;
    arm::v1::GetArmStateRequest request;
    request.set_arm(name);
    arm::v1::GetArmStateResponse response;
    EXPECT_TRUE(stub_->GetArmState(&context, request, &response).ok());
    return response.state();
  }

  // A slow sweep of the left arm's first joint by `delta` rad over `duration` seconds.
  arm::v1::ExecuteRoundRequest Sweep(double delta, double duration) {
    const common::v1::ArmState left = Arm("left");
    arm::v1::ExecuteRoundRequest request;
    request.set_round_id("test");
    auto* arm = request.mutable_trajectory()->add_arms();
    arm->set_arm("left");
    auto* start = arm->add_points();
    start->set_time_from_start_s(0.0);
    *start->mutable_positions_rad() = left.joint_positions_rad();
    auto* end = arm->add_points();
    end->set_time_from_start_s(duration);
    *end->mutable_positions_rad() = left.joint_positions_rad();
    end->set_positions_rad(0, left.joint_positions_rad(0) + delta);
    return request;
  }

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<ArmGatewayServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<arm::v1::ArmGatewayService::Stub> stub_;
};

TEST_F(ArmGatewayServiceTest, DroppingTheExecuteStreamStopsTheArmShortOfItsTarget) {
  const double start = Arm("left").joint_positions_rad(0);
  arm::v1::ExecuteRoundRequest request = Sweep(-1.0, 20.0);  // 20 s of simulated motion.
  grpc::ClientContext context;
  auto reader = stub_->ExecuteRound(&context, request);
  arm::v1::ExecuteRoundResponse event;
  double elapsed_at_drop = 0.0;
  while (reader->Read(&event)) {
    if (event.has_progress() && event.progress().elapsed_s() > 1.0) {
      elapsed_at_drop = event.progress().elapsed_s();
      context.TryCancel();  // The client goes away mid-round.
      break;
    }
  }
  reader->Finish();
  // The client's Finish does not wait for the server's round; arm states answer during a round (they never
  // wait for it), so wait until the arm reports it stopped moving.
  common::v1::ArmState after = Arm("left");
  for (const absl::Time deadline = absl::Now() + absl::Seconds(20); after.moving() && absl::Now() < deadline;) {
    after = Arm("left");
  }
  // The round has ended and the arm stopped well before the end of its sweep.
  const double travelled = std::abs(after.joint_positions_rad(0) - start);
  EXPECT_GT(travelled, 0.02) << "the arm moved before the drop";
  EXPECT_LT(travelled, 1.0 * (elapsed_at_drop + 5.0) / 20.0) << "the arm went on after the stream broke";
  EXPECT_FALSE(after.moving());
}

TEST_F(ArmGatewayServiceTest, TrajectoryThroughTheOtherArmIsRefusedAndNothingMoves) {
  const common::v1::ArmState before = Arm("left");
  arm::v1::ExecuteRoundRequest request;
  auto* arm = request.mutable_trajectory()->add_arms();
  arm->set_arm("left");
  auto* start = arm->add_points();
  *start->mutable_positions_rad() = before.joint_positions_rad();
  auto* end = arm->add_points();
  end->set_time_from_start_s(10.0);
  for (double q : {-1.5708, 0.0, 0.0, 0.0, 0.0, 0.0}) end->add_positions_rad(q);  // Stretched towards the right arm.
  grpc::ClientContext context;
  auto reader = stub_->ExecuteRound(&context, request);
  arm::v1::ExecuteRoundResponse event;
  int events = 0;
  while (reader->Read(&event)) ++events;
  const grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("safety"));
  EXPECT_EQ(events, 0);
  const common::v1::ArmState after = Arm("left");
  for (int j = 0; j < before.joint_positions_rad_size(); ++j) {
    EXPECT_NEAR(after.joint_positions_rad(j), before.joint_positions_rad(j), 1e-9);
  }
}

TEST_F(ArmGatewayServiceTest, EStopLatchesUntilReset) {
  grpc::ClientContext stop_context;
  arm::v1::StopResponse stopped;
  ASSERT_TRUE(stub_->Stop(&stop_context, arm::v1::StopRequest(), &stopped).ok());
  EXPECT_TRUE(stopped.arms(0).fault().e_stopped());
  {
    grpc::ClientContext context;
    auto reader = stub_->ExecuteRound(&context, Sweep(0.1, 1.0));
    arm::v1::ExecuteRoundResponse event;
    while (reader->Read(&event)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  grpc::ClientContext reset_context;
  arm::v1::ResetFaultResponse reset;
  ASSERT_TRUE(stub_->ResetFault(&reset_context, arm::v1::ResetFaultRequest(), &reset).ok());
  grpc::ClientContext context;
  auto reader = stub_->ExecuteRound(&context, Sweep(0.1, 1.0));
  arm::v1::ExecuteRoundResponse event;
  bool result = false;
  while (reader->Read(&event)) result |= event.has_result();
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_TRUE(result);
}

}  // namespace
}  // namespace exs2d::arm_gateway
