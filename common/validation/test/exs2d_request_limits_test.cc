// The project's bound table (Exs2dRequestLimits): it resolves whole against every proto of proto/exs2d, every
// service's empty and typical requests pass it, and the requests of issue 17's findings are refused with the
// field named. ServerRunner applies this same validator to every request (common/server/test proves the
// wiring; tests/integration/request_limits_test.cc sends these requests to the real service processes).
#include "common/validation/exs2d_request_limits.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "exs2d/arm/v1/arm_gateway.pb.h"
#include "exs2d/coordination/v1/coordination.pb.h"
#include "exs2d/grounding/v1/grounding.pb.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"
#include "exs2d/subtask/v1/subtask_generator.pb.h"

namespace exs2d::validation {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

absl::Status Check(const google::protobuf::Message& request) { return Exs2dRequestValidator()->Check(request); }

// Link every generated request type and visit each service's methods.
std::vector<const google::protobuf::ServiceDescriptor*> ProjectServices() {
  return {exs2d::arm::v1::ListArmsRequest::descriptor()->file()->service(0),
          exs2d::grounding::v1::DetectRequest::descriptor()->file()->service(0),
          exs2d::subtask::v1::GenerateSubtasksRequest::descriptor()->file()->service(0),
          exs2d::coordination::v1::PlanRoundRequest::descriptor()->file()->service(0),
          exs2d::orchestrator::v1::ExecuteTaskRequest::descriptor()->file()->service(0)};
}

exs2d::common::v1::GroundedAction TypicalAction(const std::string& subtask_id) {
  exs2d::common::v1::GroundedAction action;
  action.set_subtask_id(subtask_id);
  action.mutable_pick_pose()->mutable_position_m()->set_x(0.4);
  action.mutable_pick_pose()->mutable_orientation()->set_w(1);
  action.mutable_place_pose()->mutable_position_m()->set_y(-0.2);
  action.mutable_place_pose()->mutable_orientation()->set_w(1);
  action.set_place_yaw_rad(-3.0);
  action.set_confidence(0.93);
  action.set_object_height_m(0.04);
  action.set_object_size_x_m(0.04);
  action.set_object_size_y_m(0.04);
  return action;
}

exs2d::coordination::v1::PlanRoundRequest TypicalPlanRound() {
  exs2d::coordination::v1::PlanRoundRequest request;
  for (int i = 1; i <= 6; ++i) {
    exs2d::common::v1::Subtask* subtask = request.mutable_dag()->add_subtasks();
    subtask->set_id("s" + std::to_string(i));
    subtask->set_text("put the red block in the red bowl");
    if (i > 1) subtask->add_predecessors("s" + std::to_string(i - 1));
  }
  *request.add_actions() = TypicalAction("s1");
  *request.add_actions() = TypicalAction("s2");
  for (const char* name : {"left", "right"}) {
    exs2d::common::v1::ArmState* arm = request.add_arms();
    arm->set_name(name);
    for (int j = 0; j < 6; ++j) {
      arm->add_joint_names("joint" + std::to_string(j + 1));
      arm->add_joint_positions_rad(0.1 * j - 0.3);
    }
  }
  exs2d::common::v1::Box* box = request.add_obstacles();
  box->set_id("table");
  box->mutable_pose()->mutable_position_m()->set_z(-0.01);
  box->mutable_size_m()->set_x(1.2);
  box->mutable_size_m()->set_y(0.8);
  box->mutable_size_m()->set_z(0.02);
  request.set_planning_time_s(2.0);
  return request;
}

exs2d::arm::v1::ExecuteRoundRequest TypicalRound() {
  exs2d::arm::v1::ExecuteRoundRequest request;
  request.set_round_id("t-1/r1");
  exs2d::common::v1::ArmTrajectory* arm = request.mutable_trajectory()->add_arms();
  arm->set_arm("left");
  for (int k = 0; k < 200; ++k) {
    exs2d::common::v1::JointTrajectoryPoint* point = arm->add_points();
    point->set_time_from_start_s(0.02 * k);
    for (int j = 0; j < 6; ++j) {
      point->add_positions_rad(0.001 * k);
      point->add_velocities_rad_per_s(0.05);
    }
  }
  request.mutable_trajectory()->set_duration_s(4.0);
  return request;
}

exs2d::common::v1::SceneObject Block(int i) {
  exs2d::common::v1::SceneObject object;
  object.set_id("block_" + std::to_string(i));
  object.set_category(exs2d::common::v1::OBJECT_CATEGORY_BLOCK);
  object.set_color("red");
  object.mutable_pose()->set_x_m(0.3);
  object.mutable_pose()->set_yaw_rad(0.5);
  object.set_top_height_m(0.04);
  object.mutable_size_m()->set_x(0.04);
  object.mutable_size_m()->set_y(0.04);
  object.mutable_size_m()->set_z(0.04);
  return object;
}

TEST(Exs2dRequestLimitsTest, EveryKeyNamesAFieldOfTheProjectProtos) {
  ASSERT_EQ(ProjectServices().size(), 5u);
  absl::StatusOr<std::shared_ptr<const LimitTable>> table = Exs2dRequestLimits(/*require_all_keys=*/true);
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ((*table)->entries().size(), Exs2dLimitEntries().size());
}

TEST(Exs2dRequestLimitsTest, EmptyRequestsOfEveryMethodPass) {
  int methods = 0;
  for (const google::protobuf::ServiceDescriptor* service : ProjectServices()) {
    for (int i = 0; i < service->method_count(); ++i) {
      const google::protobuf::Descriptor* input = service->method(i)->input_type();
      const google::protobuf::Message* prototype =
          google::protobuf::MessageFactory::generated_factory()->GetPrototype(input);
      ASSERT_NE(prototype, nullptr) << input->full_name();
      EXPECT_TRUE(Check(*prototype).ok()) << service->method(i)->full_name();
      ++methods;
    }
  }
  EXPECT_GE(methods, 25);
}

TEST(Exs2dRequestLimitsTest, TypicalRequestsPass) {
  EXPECT_TRUE(Check(TypicalPlanRound()).ok()) << Check(TypicalPlanRound());
  EXPECT_TRUE(Check(TypicalRound()).ok()) << Check(TypicalRound());
  exs2d::subtask::v1::GenerateSubtasksRequest generate;
  for (int i = 0; i < 20; ++i) *generate.mutable_scene()->add_objects() = Block(i);
  generate.set_instruction("put the blocks in the bowls with matching colors");
  EXPECT_TRUE(Check(generate).ok()) << Check(generate);
  exs2d::orchestrator::v1::ExecuteTaskRequest execute;
  execute.mutable_sim_episode()->set_family("blocks-in-bowls");
  execute.mutable_options()->set_deadline_s(120);
  EXPECT_TRUE(Check(execute).ok());
}

// Issue 17: "PlanRound accepts NaN / -1 / -Inf object_height_m and object sizes, NaN confidence and Inf yaw".
TEST(Exs2dRequestLimitsTest, PlanRoundWithNonPhysicalActionsIsRefusedNamingTheField) {
  struct Case {
    std::function<void(exs2d::common::v1::GroundedAction*)> corrupt;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](auto* a) { a->set_object_height_m(kNaN); }, "actions[1].object_height_m: not finite (nan)"},
      {[](auto* a) { a->set_object_height_m(-1); }, "actions[1].object_height_m: -1 is outside [0, 2]"},
      {[](auto* a) { a->set_object_height_m(-kInf); }, "actions[1].object_height_m: not finite (-inf)"},
      {[](auto* a) { a->set_object_size_x_m(kNaN); }, "actions[1].object_size_x_m: not finite (nan)"},
      {[](auto* a) { a->set_object_size_y_m(-1); }, "actions[1].object_size_y_m: -1 is outside [0, 2]"},
      {[](auto* a) { a->set_confidence(kNaN); }, "actions[1].confidence: not finite (nan)"},
      {[](auto* a) { a->set_place_yaw_rad(kInf); }, "actions[1].place_yaw_rad: not finite (inf)"},
      {[](auto* a) { a->mutable_pick_pose()->mutable_position_m()->set_z(kNaN); },
       "actions[1].pick_pose.position_m.z: not finite (nan)"},
  };
  for (const Case& c : cases) {
    exs2d::coordination::v1::PlanRoundRequest request = TypicalPlanRound();
    c.corrupt(request.mutable_actions(1));
    absl::Status status = Check(request);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(status.message(), c.message);
  }
  exs2d::coordination::v1::PlanRoundRequest request = TypicalPlanRound();
  request.mutable_obstacles(0)->mutable_size_m()->set_y(-1);
  EXPECT_EQ(Check(request).message(), "obstacles[0].size_m.y: -1 is outside [0, 10]");
  request = TypicalPlanRound();
  request.mutable_obstacles(0)->mutable_size_m()->set_x(kNaN);
  EXPECT_EQ(Check(request).message(), "obstacles[0].size_m.x: not finite (nan)");
}

// Issue 17: "ExecuteRound executes a round with NaN velocities_rad_per_s and NaN duration_s".
TEST(Exs2dRequestLimitsTest, ExecuteRoundWithNaNVelocitiesOrDurationIsRefused) {
  exs2d::arm::v1::ExecuteRoundRequest request = TypicalRound();
  request.mutable_trajectory()->mutable_arms(0)->mutable_points(17)->set_velocities_rad_per_s(2, kNaN);
  EXPECT_EQ(Check(request).message(), "trajectory.arms[0].points[17].velocities_rad_per_s[2]: not finite (nan)");
  request = TypicalRound();
  request.mutable_trajectory()->set_duration_s(kNaN);
  EXPECT_EQ(Check(request).message(), "trajectory.duration_s: not finite (nan)");
  request = TypicalRound();
  request.mutable_trajectory()->mutable_arms(0)->mutable_points(3)->set_time_from_start_s(-kInf);
  EXPECT_EQ(Check(request).message(), "trajectory.arms[0].points[3].time_from_start_s: not finite (-inf)");
}

// Issue 17: "Two tasks with a 6 MB sim_episode.family and one with a 6 MB unknown field were accepted".
TEST(Exs2dRequestLimitsTest, ExecuteTaskWithAHugeFamilyOrUnknownFieldIsRefused) {
  exs2d::orchestrator::v1::ExecuteTaskRequest request;
  request.mutable_sim_episode()->set_family(std::string(6 << 20, 'f'));
  EXPECT_EQ(Check(request).message(), "sim_episode.family: 6291456 bytes, at most 64 allowed");

  exs2d::orchestrator::v1::ExecuteTaskRequest padded;
  padded.mutable_sim_episode()->set_family("blocks-in-bowls");
  padded.GetReflection()->MutableUnknownFields(&padded)->AddLengthDelimited(15, std::string(6 << 20, 'u'));
  absl::Status status = Check(padded);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("bytes of unknown fields (field numbers 15)"));
}

// Issue 17: "GenerateSubtasks with a 40 000-object scene ran past its 60 s deadline"; "8 000 objects give a
// 4 000-subtask DAG". Refused on the count alone: object 0 is also broken, and is not what is reported.
TEST(Exs2dRequestLimitsTest, HugeScenesAreRefusedOnTheirCountBeforeAnyObjectIsRead) {
  for (int n : {40000, 8000, 129}) {
    exs2d::subtask::v1::GenerateSubtasksRequest request;
    request.set_instruction("put the blocks in the bowls with matching colors");
    *request.mutable_scene()->add_objects() = Block(0);
    request.mutable_scene()->mutable_objects(0)->set_top_height_m(kNaN);
    for (int i = 1; i < n; ++i) *request.mutable_scene()->add_objects() = Block(i);
    EXPECT_EQ(Check(request).message(),
              absl::StrCat("scene.objects: ", n, " entries, at most 128 allowed"));
  }
}

// Issue 17: "ComputeLevels checks 'at most 64' only after validation that grows faster than n^2".
TEST(Exs2dRequestLimitsTest, AFourThousandNodeDagIsRefusedOnItsCount) {
  exs2d::coordination::v1::ComputeLevelsRequest request;
  for (int i = 0; i < 4000; ++i) {
    exs2d::common::v1::Subtask* subtask = request.mutable_dag()->add_subtasks();
    subtask->set_id("s" + std::to_string(i));
    for (int p = 0; p < std::min(i, 8); ++p) subtask->add_predecessors("s" + std::to_string(i - p - 1));
  }
  EXPECT_EQ(Check(request).message(), "dag.subtasks: 4000 entries, at most 64 allowed");
  request.mutable_dag()->mutable_subtasks()->DeleteSubrange(64, 4000 - 64);
  EXPECT_TRUE(Check(request).ok()) << Check(request);
}

}  // namespace
}  // namespace exs2d::validation
