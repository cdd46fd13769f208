// The coordinator's gRPC surface carries simultaneity groups end to end: ComputeLevels puts a group's members
// in one level and lists them as ready only together; PlanSchedule and PlanRound give the group one round on
// both arms; malformed groups are INVALID_ARGUMENT naming the field and the ids, and a group in sequential
// mode is FAILED_PRECONDITION "needs two arms". A real server on loopback port 0 over the default sim cell.
#include "services/coordinator/coordination_service.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/geometry/proto_geometry.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/coordination_conversions.h"

namespace exs2d::coordinator {
namespace {

namespace cv1 = exs2d::coordination::v1;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::UnorderedElementsAre;

class CoordinationServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<cell::CellConfig> config = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
    ASSERT_TRUE(config.ok()) << config.status();
    cell::CellModelOptions cell_options;
    cell_options.collision.padding_m = 0.005;
    absl::StatusOr<std::unique_ptr<cell::CellModel>> model = cell::CellModel::Create(*config, cell_options);
    ASSERT_TRUE(model.ok()) << model.status();
    cell_ = std::shared_ptr<const cell::CellModel>(std::move(*model));
    CoordinatorOptions options;
    options.planner.joint.timeout_s = 2.0;
    service_ = std::make_unique<CoordinationServiceImpl>(cell_, options);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = cv1::CoordinationService::NewStub(
        grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override { server_->Shutdown(); }

  static void AddSubtask(common::v1::SubtaskDag* dag, const std::string& id, const std::string& group,
                         std::vector<std::string> predecessors = {}) {
    common::v1::Subtask* subtask = dag->add_subtasks();
    subtask->set_id(id);
    subtask->set_text(absl::StrCat("move ", id));
    subtask->set_simultaneity_group(group);
    for (const std::string& p : predecessors) subtask->add_predecessors(p);
  }

  // A 2 cm corner at (x, y) on the table, moved to (px, py).
  static void AddCorner(cv1::PlanRoundRequest* request, const std::string& id, double x, double y, double px,
                        double py) {
    common::v1::Box* box = request->add_obstacles();
    box->set_id(absl::StrCat("corner_", id));
    *box->mutable_pose() = geometry::ToProto(robot::MakePoseXyzYaw(Eigen::Vector3d(x, y, 0.01), 0.0));
    *box->mutable_size_m() = geometry::ToProto(Eigen::Vector3d(0.02, 0.02, 0.02));
    // As production sends it: the grounded action with the id of the object it picks.
    cv1::ActionWithObjects* grounded = request->add_grounded_actions();
    grounded->set_pick_object_id(box->id());
    common::v1::GroundedAction* action = grounded->mutable_action();
    action->set_subtask_id(id);
    *action->mutable_pick_pose() =
        geometry::ToProto(robot::TopDownToolPose(Eigen::Vector3d(x, y, 0.02), 0.0));
    *action->mutable_place_pose() =
        geometry::ToProto(robot::TopDownToolPose(Eigen::Vector3d(px, py, 0.03), 0.0));
    action->set_object_height_m(0.02);
    action->set_object_size_x_m(0.02);
    action->set_object_size_y_m(0.02);
    action->set_confidence(1.0);
  }

  cv1::PlanRoundRequest FoldRound() const {
    cv1::PlanRoundRequest request;
    AddSubtask(request.mutable_dag(), "g1", "fold");
    AddSubtask(request.mutable_dag(), "g2", "fold");
    AddCorner(&request, "g1", 0.28, 0.22, 0.42, 0.22);
    AddCorner(&request, "g2", 0.33, -0.18, 0.46, -0.24);
    for (const cell::CellArm& arm : cell_->arms()) {
      common::v1::ArmState* state = request.add_arms();
      state->set_name(arm.name);
      for (int j = 0; j < arm.park_joints.size(); ++j) state->add_joint_positions_rad(arm.park_joints[j]);
    }
    return request;
  }

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<CoordinationServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<cv1::CoordinationService::Stub> stub_;
};

TEST_F(CoordinationServiceTest, ComputeLevelsKeepsAGroupInOneLevelAndReadyOnlyTogether) {
  cv1::ComputeLevelsRequest request;
  AddSubtask(request.mutable_dag(), "a", "");
  AddSubtask(request.mutable_dag(), "g1", "fold", {"a"});
  AddSubtask(request.mutable_dag(), "g2", "fold");
  cv1::ComputeLevelsResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->ComputeLevels(&context, request, &response).ok());
  ASSERT_EQ(response.levels_size(), 2);
  EXPECT_THAT(response.levels(0).subtask_ids(), ElementsAre("a"));
  EXPECT_THAT(response.levels(1).subtask_ids(), ElementsAre("g1", "g2"));
  EXPECT_THAT(response.ready_subtask_ids(), ElementsAre("a"));  // g2 waits for g1's predecessor.
  EXPECT_EQ(response.rounds_lower_bound(), 2u);
  request.add_done_subtask_ids("a");
  grpc::ClientContext again;
  ASSERT_TRUE(stub_->ComputeLevels(&again, request, &response).ok());
  EXPECT_THAT(response.ready_subtask_ids(), UnorderedElementsAre("g1", "g2"));
}

TEST_F(CoordinationServiceTest, MalformedGroupsAreInvalidArgumentNamingTheFieldAndIds) {
  struct Case {
    std::string name;
    std::vector<std::tuple<std::string, std::string, std::vector<std::string>>> subtasks;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"one member",
       {{"g1", "fold", {}}, {"x", "", {}}},
       "subtasks[0].simultaneity_group: group \"fold\" has 1 member (g1)"},
      {"three members", {{"g1", "g", {}}, {"g2", "g", {}}, {"g3", "g", {}}}, "has 3 members (g1, g2, g3)"},
      {"dependent",
       {{"g1", "g", {}}, {"m", "", {"g1"}}, {"g2", "g", {"m"}}},
       "subtasks[2].simultaneity_group: \"g2\" depends transitively on \"g1\""}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    cv1::ComputeLevelsRequest levels;
    cv1::PlanRoundRequest round = FoldRound();
    round.clear_dag();
    for (const auto& [id, group, predecessors] : c.subtasks) {
      AddSubtask(levels.mutable_dag(), id, group, predecessors);
      AddSubtask(round.mutable_dag(), id, group, predecessors);
    }
    cv1::ComputeLevelsResponse levels_response;
    grpc::ClientContext levels_context;
    const grpc::Status status = stub_->ComputeLevels(&levels_context, levels, &levels_response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(status.error_message(), HasSubstr(c.expected));
    cv1::PlanRoundResponse round_response;
    grpc::ClientContext round_context;
    const grpc::Status planned = stub_->PlanRound(&round_context, round, &round_response);
    EXPECT_EQ(planned.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(planned.error_message(), HasSubstr(c.expected));
  }
}

TEST_F(CoordinationServiceTest, PlanRoundRunsTheGroupOnBothArmsTogether) {
  cv1::PlanRoundResponse response;
  grpc::ClientContext context;
  const grpc::Status status = stub_->PlanRound(&context, FoldRound(), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(response.assignments_size(), 2);
  EXPECT_NE(response.assignments(0).arm(), response.assignments(1).arm());
  std::set<std::string> ids = {response.assignments(0).subtask_id(), response.assignments(1).subtask_id()};
  EXPECT_EQ(ids, (std::set<std::string>{"g1", "g2"}));
  for (const cv1::Assignment& assignment : response.assignments()) {
    EXPECT_FALSE(assignment.pipelined());
    EXPECT_FALSE(assignment.relay());
  }
  EXPECT_FALSE(response.single_arm_fallback());
  // Both grasps at one instant, both releases at another, on the shared clock.
  std::map<std::string, std::vector<double>> times;
  for (const common::v1::ArmTrajectory& arm : response.trajectory().arms()) {
    for (const common::v1::GripperEvent& event : arm.gripper_events()) {
      times[event.command() == common::v1::GRIPPER_COMMAND_SUCTION_ON ? "grasp" : "release"].push_back(
          event.time_from_start_s());
    }
  }
  ASSERT_EQ(times["grasp"].size(), 2u);
  ASSERT_EQ(times["release"].size(), 2u);
  EXPECT_EQ(times["grasp"][0], times["grasp"][1]);
  EXPECT_EQ(times["release"][0], times["release"][1]);
}

// The subtasks a failed PlanRound names in its trailing metadata (coordination.v1.PlanRoundFailure), and
// whether it says the failure lasts.
std::set<std::string> NamedSubtasks(const grpc::ClientContext& context, bool* lasting = nullptr) {
  std::set<std::string> named;
  const auto& trailers = context.GetServerTrailingMetadata();
  auto it = trailers.find(kPlanRoundFailureMetadataKey);
  if (it == trailers.end()) return named;
  cv1::PlanRoundFailure failure;
  if (!failure.ParseFromString(std::string(it->second.data(), it->second.size()))) return {"(unparsable)"};
  for (const cv1::UnplannableSubtask& subtask : failure.subtasks()) named.insert(subtask.subtask_id());
  if (lasting != nullptr) *lasting = failure.lasting();
  return named;
}

// Issue 20: "needs two arms" names the group's members, so the caller charges them and nothing else; and
// it lasts (no arm comes back, the mode does not change), so the caller does not retry them.
TEST_F(CoordinationServiceTest, SequentialModeAndOneArmNeedTwoArms) {
  cv1::PlanRoundRequest request = FoldRound();
  request.set_allocation_mode(cv1::ALLOCATION_MODE_SEQUENTIAL);
  cv1::PlanRoundResponse response;
  grpc::ClientContext context;
  grpc::Status status = stub_->PlanRound(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("needs two arms"));
  bool lasting = false;
  EXPECT_EQ(NamedSubtasks(context, &lasting), (std::set<std::string>{"g1", "g2"}));
  EXPECT_TRUE(lasting);
  request = FoldRound();
  request.add_excluded_arms("right");
  grpc::ClientContext one_arm;
  status = stub_->PlanRound(&one_arm, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("needs two arms; only \"left\" is available"));
  lasting = false;
  EXPECT_EQ(NamedSubtasks(one_arm, &lasting), (std::set<std::string>{"g1", "g2"}));
  EXPECT_TRUE(lasting);
}

TEST_F(CoordinationServiceTest, PlanScheduleGivesTheGroupOneRound) {
  const cv1::PlanRoundRequest round = FoldRound();
  cv1::PlanScheduleRequest request;
  *request.mutable_dag() = round.dag();
  AddSubtask(request.mutable_dag(), "x", "", {"g1"});
  for (const cv1::ActionWithObjects& grounded : round.grounded_actions())
    *request.add_actions() = grounded.action();
  common::v1::GroundedAction* x = request.add_actions();
  *x = round.grounded_actions(0).action();
  x->set_subtask_id("x");
  *request.mutable_arms() = round.arms();
  cv1::PlanScheduleResponse response;
  grpc::ClientContext context;
  const grpc::Status status = stub_->PlanSchedule(&context, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(response.rounds_size(), 2);
  ASSERT_EQ(response.rounds(0).assignments_size(), 2);
  std::set<std::string> first = {response.rounds(0).assignments(0).subtask_id(),
                                 response.rounds(0).assignments(1).subtask_id()};
  EXPECT_EQ(first, (std::set<std::string>{"g1", "g2"}));
  EXPECT_EQ(response.rounds_lower_bound(), 2u);  // x waits for the whole group: no pipelining with a member.
}

}  // namespace
}  // namespace exs2d::coordinator
