// Issue 17, point 1, against the real service processes: every server checks its requests against the
// project's bounds (common/validation, installed by ServerRunner) before any work, so the hostile requests of
// the issue are INVALID_ARGUMENT naming the field, nothing is stored or moved, and the services keep serving.
// One stack for the whole suite; the wall time of each refusal is printed ([integration] lines), not asserted.
#include <grpcpp/grpcpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "exs2d/coordination/v1/coordination.grpc.pb.h"
#include "exs2d/subtask/v1/subtask_generator.grpc.pb.h"
#include "tests/integration/service_stack.h"

namespace exs2d::integration {
namespace {

namespace v1 = ::exs2d::orchestrator::v1;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void SetDeadline(grpc::ClientContext* context, int seconds = 30) {
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
}

class RequestLimitsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<std::unique_ptr<ServiceStack>> started = ServiceStack::Start(ServiceStackOptions{});
    ASSERT_TRUE(started.ok()) << started.status();
    stack_ = started->release();
  }
  static void TearDownTestSuite() {
    delete stack_;
    stack_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(stack_, nullptr); }

  static std::shared_ptr<grpc::Channel> Channel(const std::string& target) {
    grpc::ChannelArguments args;
    args.SetMaxSendMessageSize(64 << 20);
    return grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
  }

  static ServiceStack* stack_;
};

ServiceStack* RequestLimitsTest::stack_ = nullptr;

grpc::Status Execute(v1::OrchestratorService::Stub* stub, const v1::ExecuteTaskRequest& request, int* events) {
  grpc::ClientContext context;
  SetDeadline(&context);
  auto reader = stub->ExecuteTask(&context, request);
  v1::ExecuteTaskResponse response;
  *events = 0;
  while (reader->Read(&response)) ++*events;
  return reader->Finish();
}

TEST_F(RequestLimitsTest, TheOrchestratorStoresNothingOversizedAndListTasksKeepsWorking) {
  v1::OrchestratorService::Stub* stub = stack_->orchestrator();
  int events = 0;
  for (int i = 0; i < 2; ++i) {
    v1::ExecuteTaskRequest family;
    family.mutable_sim_episode()->set_family(std::string(6 << 20, 'f'));
    grpc::Status status = Execute(stub, family, &events);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message(), "sim_episode.family: 6291456 bytes, at most 64 allowed");
    EXPECT_EQ(events, 0);
  }
  v1::ExecuteTaskRequest padded;
  padded.mutable_sim_episode()->set_family("blocks-in-bowls");
  padded.GetReflection()->MutableUnknownFields(&padded)->AddLengthDelimited(40, std::string(6 << 20, 'u'));
  grpc::Status status = Execute(stub, padded, &events);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("bytes of unknown fields (field numbers 40)"));

  for (uint32_t page_size : {0u, 3u}) {
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::ListTasksRequest list;
    list.set_page_size(page_size);
    v1::ListTasksResponse response;
    grpc::Status listed = stack_->orchestrator()->ListTasks(&context, list, &response);
    EXPECT_TRUE(listed.ok()) << listed.error_message();
    EXPECT_EQ(response.tasks_size(), 0) << "nothing was stored";
  }
}

TEST_F(RequestLimitsTest, PlanRoundWithNonFiniteOrNegativeActionsIsRefused) {
  auto stub = exs2d::coordination::v1::CoordinationService::NewStub(Channel(stack_->coordinator_target()));
  struct Case {
    double height, size_x, confidence, yaw;
    std::string field;
  };
  const Case cases[] = {{kNaN, 0.04, 0.9, 0, "actions[0].object_height_m: not finite (nan)"},
                        {-1, 0.04, 0.9, 0, "actions[0].object_height_m: -1 is outside [0, 2]"},
                        {-INFINITY, 0.04, 0.9, 0, "actions[0].object_height_m: not finite (-inf)"},
                        {0.04, kNaN, 0.9, 0, "actions[0].object_size_x_m: not finite (nan)"},
                        {0.04, 0.04, kNaN, 0, "actions[0].confidence: not finite (nan)"},
                        {0.04, 0.04, 0.9, INFINITY, "actions[0].place_yaw_rad: not finite (inf)"}};
  for (const Case& c : cases) {
    exs2d::coordination::v1::PlanRoundRequest request;
    request.mutable_dag()->add_subtasks()->set_id("s1");
    exs2d::common::v1::GroundedAction* action = request.add_actions();
    action->set_subtask_id("s1");
    action->mutable_pick_pose()->mutable_orientation()->set_w(1);
    action->mutable_place_pose()->mutable_orientation()->set_w(1);
    action->set_object_height_m(c.height);
    action->set_object_size_x_m(c.size_x);
    action->set_object_size_y_m(0.04);
    action->set_confidence(c.confidence);
    action->set_place_yaw_rad(c.yaw);
    grpc::ClientContext context;
    SetDeadline(&context);
    exs2d::coordination::v1::PlanRoundResponse response;
    grpc::Status status = stub->PlanRound(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.field;
    EXPECT_EQ(status.error_message(), c.field);
  }
}

TEST_F(RequestLimitsTest, AFourThousandNodeComputeLevelsIsRefusedBeforeItsValidation) {
  auto stub = exs2d::coordination::v1::CoordinationService::NewStub(Channel(stack_->coordinator_target()));
  exs2d::coordination::v1::ComputeLevelsRequest request;
  for (int i = 0; i < 4000; ++i) {
    exs2d::common::v1::Subtask* subtask = request.mutable_dag()->add_subtasks();
    subtask->set_id("s" + std::to_string(i));
    for (int p = 1; p <= std::min(i, 16); ++p) subtask->add_predecessors("s" + std::to_string(i - p));
  }
  grpc::ClientContext context;
  SetDeadline(&context);
  exs2d::coordination::v1::ComputeLevelsResponse response;
  const absl::Time start = absl::Now();
  grpc::Status status = stub->ComputeLevels(&context, request, &response);
  std::printf("[integration] ComputeLevels with 4000 nodes refused in %.1f ms (was 2.85 s of validation)\n",
              absl::ToDoubleMilliseconds(absl::Now() - start));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "dag.subtasks: 4000 entries, at most 64 allowed");
}

TEST_F(RequestLimitsTest, HugeScenesAreRefusedBeforeSubtaskGenerationStarts) {
  auto stub = exs2d::subtask::v1::SubtaskService::NewStub(Channel(stack_->subtask_generator_target()));
  for (int n : {40000, 8000}) {
    exs2d::subtask::v1::GenerateSubtasksRequest request;
    request.set_instruction("put the blocks in the bowls with matching colors");
    for (int i = 0; i < n; ++i) {
      exs2d::common::v1::SceneObject* object = request.mutable_scene()->add_objects();
      object->set_id("block_" + std::to_string(i));
      object->set_category(i % 2 == 0 ? exs2d::common::v1::OBJECT_CATEGORY_BLOCK
                                      : exs2d::common::v1::OBJECT_CATEGORY_BOWL);
      object->set_color("red");
      object->mutable_size_m()->set_x(0.04);
    }
    grpc::ClientContext context;
    SetDeadline(&context, 60);
    exs2d::subtask::v1::GenerateSubtasksResponse response;
    const absl::Time start = absl::Now();
    grpc::Status status = stub->GenerateSubtasks(&context, request, &response);
    std::printf("[integration] GenerateSubtasks with %d objects refused in %.1f ms\n", n,
                absl::ToDoubleMilliseconds(absl::Now() - start));
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message(), absl::StrCat("scene.objects: ", n, " entries, at most 128 allowed"));
  }
}

TEST_F(RequestLimitsTest, ExecuteRoundWithNaNVelocitiesOrDurationMovesNothing) {
  exs2d::arm::v1::ListArmsResponse arms;
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    ASSERT_TRUE(stack_->arm_gateway()->ListArms(&context, exs2d::arm::v1::ListArmsRequest(), &arms).ok());
    ASSERT_GT(arms.arms_size(), 0);
  }
  const exs2d::common::v1::ArmState& arm = arms.arms(0);
  for (bool nan_duration : {false, true}) {
    exs2d::arm::v1::ExecuteRoundRequest request;
    request.set_round_id("hostile");
    exs2d::common::v1::ArmTrajectory* trajectory = request.mutable_trajectory()->add_arms();
    trajectory->set_arm(arm.name());
    for (int k = 0; k < 3; ++k) {
      exs2d::common::v1::JointTrajectoryPoint* point = trajectory->add_points();
      point->set_time_from_start_s(0.5 * k);
      for (double q : arm.joint_positions_rad()) {
        point->add_positions_rad(q + 0.05 * k);
        point->add_velocities_rad_per_s(nan_duration || k == 0 ? 0.0 : kNaN);
      }
    }
    request.mutable_trajectory()->set_duration_s(nan_duration ? kNaN : 1.0);
    grpc::ClientContext context;
    SetDeadline(&context);
    auto reader = stack_->arm_gateway()->ExecuteRound(&context, request);
    exs2d::arm::v1::ExecuteRoundResponse response;
    int messages = 0;
    while (reader->Read(&response)) ++messages;
    grpc::Status status = reader->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr(nan_duration ? "trajectory.duration_s: not finite (nan)"
                                                                : "velocities_rad_per_s[0]: not finite (nan)"));
    EXPECT_EQ(messages, 0);
  }
  exs2d::arm::v1::ListArmsResponse after;
  grpc::ClientContext context;
  SetDeadline(&context);
  ASSERT_TRUE(stack_->arm_gateway()->ListArms(&context, exs2d::arm::v1::ListArmsRequest(), &after).ok());
  EXPECT_EQ(after.arms(0).joint_positions_rad().size(), arm.joint_positions_rad().size());
  for (int j = 0; j < arm.joint_positions_rad_size(); ++j) {
    EXPECT_NEAR(after.arms(0).joint_positions_rad(j), arm.joint_positions_rad(j), 1e-3) << "joint " << j;
  }
  EXPECT_FALSE(after.arms(0).moving());
}

}  // namespace
}  // namespace exs2d::integration
