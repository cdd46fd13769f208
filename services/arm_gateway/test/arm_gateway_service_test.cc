// The gateway service over a real sim world: a dropped execute stream stops the arms; a trajectory through
// the other arm is refused before anything moves; e-stop latches until ResetFault; an unknown arm is
// NOT_FOUND in every RPC; world ids differ across gateway restarts; the per-client world quota, world
// ownership and the idle reaper (issue 17 points 4 and 10).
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
using ::testing::Not;

class ArmGatewayServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { Start(GatewayOptions()); }

  // (Re)starts the gateway on a fresh loopback port: a restart, for the world-id tests.
  void Start(GatewayOptions options) {
    if (server_ != nullptr) server_->Shutdown();
    server_.reset();
    service_.reset();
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
                                                       std::move(options));
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    stub_ = arm::v1::ArmGatewayService::NewStub(
        grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override { server_->Shutdown(); }

  // A context whose calls come from the client holding `token` (none: the peer address is the identity).
  static std::unique_ptr<grpc::ClientContext> As(const std::string& token) {
    auto context = std::make_unique<grpc::ClientContext>();
    if (!token.empty()) context->AddMetadata("authorization", absl::StrCat("Bearer ", token));
    return context;
  }

  absl::StatusOr<std::string> CreateWorld(const std::string& token) {
    arm::v1::CreateWorldResponse created;
    grpc::Status status = stub_->CreateWorld(As(token).get(), arm::v1::CreateWorldRequest(), &created);
    if (!status.ok())
      return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
    return created.world_id();
  }

  grpc::Status DeleteWorld(const std::string& token, const std::string& world_id) {
    arm::v1::DeleteWorldRequest request;
    request.set_world_id(world_id);
    arm::v1::DeleteWorldResponse response;
    return stub_->DeleteWorld(As(token).get(), request, &response);
  }

  grpc::StatusCode ListArmsCode(const std::string& world_id) {
    grpc::ClientContext context;
    arm::v1::ListArmsRequest request;
    request.set_world_id(world_id);
    arm::v1::ListArmsResponse response;
    return stub_->ListArms(&context, request, &response).error_code();
  }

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

// Issue 17 point 10: the same code for an unknown arm in ExecuteRound, ResetFault and GetArmState; a
// malformed trajectory for a known arm stays INVALID_ARGUMENT.
TEST_F(ArmGatewayServiceTest, AnUnknownArmIsNotFoundInEveryRpcAndAMalformedTrajectoryInvalidArgument) {
  arm::v1::ExecuteRoundRequest request = Sweep(0.1, 1.0);
  request.mutable_trajectory()->mutable_arms(0)->set_arm("middle");
  {
    grpc::ClientContext context;
    auto reader = stub_->ExecuteRound(&context, request);
    arm::v1::ExecuteRoundResponse event;
    while (reader->Read(&event)) {
    }
    const grpc::Status status = reader->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr("trajectory.arms[0].arm"));
  }
  {
    grpc::ClientContext context;
    arm::v1::ResetFaultRequest reset;
    reset.set_arm("middle");
    arm::v1::ResetFaultResponse response;
    const grpc::Status status = stub_->ResetFault(&context, reset, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr("middle"));
  }
  {
    grpc::ClientContext context;
    arm::v1::GetArmStateRequest get;
    get.set_arm("middle");
    arm::v1::GetArmStateResponse response;
    EXPECT_EQ(stub_->GetArmState(&context, get, &response).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  arm::v1::ExecuteRoundRequest malformed = Sweep(0.1, 1.0);
  malformed.mutable_trajectory()->mutable_arms(0)->mutable_points(1)->mutable_positions_rad()->RemoveLast();
  grpc::ClientContext context;
  auto reader = stub_->ExecuteRound(&context, malformed);
  arm::v1::ExecuteRoundResponse event;
  while (reader->Read(&event)) {
  }
  const grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_THAT(status.error_message(), HasSubstr("trajectory.arms[0]"));
}

// Issue 17 point 4: "w1" named two tasks after a gateway restart. Generated ids carry a per-process prefix.
TEST_F(ArmGatewayServiceTest, GeneratedWorldIdsDifferWithinAndAcrossGatewayProcesses) {
  absl::StatusOr<std::string> first = CreateWorld("");
  absl::StatusOr<std::string> second = CreateWorld("");
  ASSERT_TRUE(first.ok() && second.ok()) << first.status() << second.status();
  EXPECT_NE(*first, *second);
  Start(GatewayOptions());  // A restart: a new process draws a new prefix.
  absl::StatusOr<std::string> after_restart = CreateWorld("");
  ASSERT_TRUE(after_restart.ok()) << after_restart.status();
  EXPECT_NE(*after_restart, *first);
  EXPECT_NE(*after_restart, *second);
  EXPECT_EQ(ListArmsCode(*first), grpc::StatusCode::NOT_FOUND);
  // The shape, with the prefix pinned: w<8 hex>-<n>.
  GatewayOptions pinned;
  pinned.world_id_boot = "0000abcd";
  Start(pinned);
  absl::StatusOr<std::string> shaped = CreateWorld("");
  ASSERT_TRUE(shaped.ok()) << shaped.status();
  EXPECT_EQ(*shaped, "w0000abcd-1");
}

TEST_F(ArmGatewayServiceTest, APerClientWorldQuotaIsResourceExhaustedNamingItAndOnlyTheOwnerDeletes) {
  GatewayOptions options;
  options.max_worlds = 4;
  options.max_worlds_per_client = 2;
  Start(options);
  absl::StatusOr<std::string> a1 = CreateWorld("alpha");
  absl::StatusOr<std::string> a2 = CreateWorld("alpha");
  ASSERT_TRUE(a1.ok() && a2.ok()) << a1.status() << a2.status();
  absl::StatusOr<std::string> a3 = CreateWorld("alpha");
  EXPECT_EQ(a3.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(a3.status().message()), HasSubstr("sim.max_worlds_per_client"));
  EXPECT_THAT(std::string(a3.status().message()), Not(HasSubstr("alpha")));  // The token never shows.
  // Another client still gets worlds; without a token the identity is the peer's address.
  absl::StatusOr<std::string> b1 = CreateWorld("beta");
  ASSERT_TRUE(b1.ok()) << b1.status();
  absl::StatusOr<std::string> anonymous = CreateWorld("");
  ASSERT_TRUE(anonymous.ok()) << anonymous.status();
  // The gateway-wide cap: 4 worlds besides the default one.
  absl::StatusOr<std::string> full = CreateWorld("gamma");
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(full.status().message()), HasSubstr("sim.max_worlds"));
  // Nobody but the owner deletes a world (a running task's world was anyone's to delete).
  EXPECT_EQ(DeleteWorld("beta", *a1).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(DeleteWorld("", *a1).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(ListArmsCode(*a1), grpc::StatusCode::OK);
  EXPECT_TRUE(DeleteWorld("alpha", *a1).ok());
  EXPECT_EQ(ListArmsCode(*a1), grpc::StatusCode::NOT_FOUND);
  absl::StatusOr<std::string> again = CreateWorld("alpha");
  EXPECT_TRUE(again.ok()) << again.status();
}

// A thread-safe clock the test moves (the reaper thread reads it too).
class ManualClock {
 public:
  absl::Time Now() {
    absl::MutexLock lock(&mutex_);
    return now_;
  }
  void Advance(absl::Duration d) {
    absl::MutexLock lock(&mutex_);
    now_ += d;
  }

 private:
  absl::Mutex mutex_;
  absl::Time now_ = absl::FromUnixSeconds(1700000000);
};

TEST_F(ArmGatewayServiceTest, WorldsNoRpcNamedForTheIdleTimeoutAreReapedAndFreeTheirQuota) {
  auto clock = std::make_shared<ManualClock>();
  GatewayOptions options;
  options.max_worlds_per_client = 2;
  options.world_idle_timeout_s = 60.0;
  options.clock = [clock] { return clock->Now(); };
  Start(options);
  absl::StatusOr<std::string> idle = CreateWorld("alpha");
  absl::StatusOr<std::string> used = CreateWorld("alpha");
  ASSERT_TRUE(idle.ok() && used.ok()) << idle.status() << used.status();
  clock->Advance(absl::Seconds(40));
  EXPECT_EQ(service_->ReapIdleWorlds(), 0);              // Not idle long enough.
  EXPECT_EQ(ListArmsCode(*used), grpc::StatusCode::OK);  // Any RPC naming a world keeps it.
  clock->Advance(absl::Seconds(30));
  service_->ReapIdleWorlds();  // The background reaper may have got there first: judge by what is left.
  EXPECT_EQ(ListArmsCode(*idle), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ListArmsCode(*used), grpc::StatusCode::OK);
  EXPECT_EQ(ListArmsCode(""), grpc::StatusCode::OK);  // The default world is never reaped.
  // The reaped world no longer counts against alpha's quota of 2.
  absl::StatusOr<std::string> replacement = CreateWorld("alpha");
  EXPECT_TRUE(replacement.ok()) << replacement.status();
}

}  // namespace
}  // namespace exs2d::arm_gateway
