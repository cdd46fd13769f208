// MotionBuilder (the motion stage of PlanRound) on the default simulated cell
// (deploy/cells/sim_default.yaml), called directly with a given assignment and kinematics solved by
// SolveAction, as the candidate loop calls it: the phases run in order with the grasp at the pick and the
// release at the place, a pair picks and releases together, an unavailable arm never moves, return_to_park
// decides where the round ends, the place target is no obstacle while another box there fails the place
// descent with a typed failure, and a malformed round or builder is INVALID_ARGUMENT naming the field. Every
// trajectory returned is re-checked independently (RoundPlannerFixture::ExpectSafe).
#include "services/coordinator/motion/motion_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/action_kinematics.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::Action;
using testing::Block;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class MotionBuilderTest : public testing::RoundPlannerFixture {
 protected:
  std::vector<Eigen::VectorXd> Park() const { return {planner_->park_joints(0), planner_->park_joints(1)}; }

  Eigen::VectorXd ParkedStart() const {
    Eigen::VectorXd start(12);
    start << planner_->park_joints(0), planner_->park_joints(1);
    return start;
  }

  std::unique_ptr<MotionBuilder> Builder(const RoundPlannerOptions& options) const {
    absl::StatusOr<std::unique_ptr<MotionBuilder>> builder =
        MotionBuilder::Create(planning_cell_, options, Park());
    EXPECT_TRUE(builder.ok()) << builder.status();
    return builder.ok() ? *std::move(builder) : nullptr;
  }

  // Builds `round` with kinematics solved on the fly against `scene`, as RoundPlanner::PlanAssignment does.
  absl::StatusOr<DualArmTrajectory> Build(const MotionBuilder& builder, const ScheduledRound& round,
                                          const std::vector<PickPlaceAction>& actions,
                                          const std::vector<robot::BoxObstacle>& scene,
                                          const Eigen::VectorXd& start,
                                          const std::vector<bool>& available = {true, true}) {
    absl::StatusOr<IkAcceptor> acceptor = IkAcceptor::Create(*planning_cell_);
    if (!acceptor.ok()) return acceptor.status();
    PickAcceptors pick_acceptors(*planning_cell_, scene, *acceptor);
    std::vector<std::unique_ptr<ArmKinematics>> solved;
    const KinematicsLookup lookup =
        [&](int k, const PickPlaceAction& action) -> absl::StatusOr<const ArmKinematics*> {
      absl::StatusOr<ArmFilters> filters = pick_acceptors.For(action, start, 6 * k);
      if (!filters.ok()) return filters.status();
      absl::StatusOr<ArmKinematics> result = SolveAction(
          planning_cell_->arms()[k], action, start.segment(6 * k, 6), *filters, planner_->options());
      if (!result.ok()) return result.status();
      solved.push_back(std::make_unique<ArmKinematics>(*std::move(result)));
      return solved.back().get();
    };
    return builder.Build(round, actions, lookup, start, available, scene);
  }

  static ScheduledRound Round(std::vector<std::pair<std::string, std::string>> subtask_and_arm) {
    ScheduledRound round;
    for (const auto& [subtask, arm] : subtask_and_arm) {
      ScheduledAction action;
      action.subtask_id = subtask;
      action.arm = arm;
      round.actions.push_back(action);
    }
    return round;
  }

  static std::vector<std::string> PhaseNames(const DualArmTrajectory& trajectory) {
    std::vector<std::string> names;
    for (const MotionPhase& phase : trajectory.phases) names.push_back(phase.name);
    return names;
  }

  RoundRequest Checked(const std::vector<robot::BoxObstacle>& scene,
                       const std::vector<PickPlaceAction>& actions) {
    RoundRequest request;
    request.scene_boxes = scene;
    request.actions = actions;
    return request;
  }
};

TEST_F(MotionBuilderTest, OneActionRunsEveryPhaseInOrderWithTheIdleArmParked) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const std::vector<robot::BoxObstacle> scene = {red, Block("green", 0.40, 0.0)};
  const std::vector<PickPlaceAction> actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  std::unique_ptr<MotionBuilder> builder = Builder(planner_->options());
  ASSERT_NE(builder, nullptr);
  absl::StatusOr<DualArmTrajectory> trajectory =
      Build(*builder, Round({{"s1", "left"}}), actions, scene, ParkedStart());
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();

  EXPECT_THAT(PhaseNames(*trajectory), ElementsAre("hover", "descend", "grasp", "lift", "transport",
                                                   "descend_to_place", "release", "retreat", "park"));
  for (size_t i = 1; i < trajectory->phases.size(); ++i) {
    EXPECT_EQ(trajectory->phases[i].start_s, trajectory->phases[i - 1].end_s) << trajectory->phases[i].name;
  }
  EXPECT_EQ(trajectory->phases.back().end_s, trajectory->duration_s());
  ASSERT_EQ(trajectory->events.size(), 2u);
  const GripperEvent& grasp = trajectory->events[0];
  const GripperEvent& release = trajectory->events[1];
  EXPECT_EQ(grasp.action, GripperAction::kGrasp);
  EXPECT_EQ(release.action, GripperAction::kRelease);
  EXPECT_EQ(grasp.arm, "left");
  EXPECT_EQ(release.subtask_id, "s1");
  EXPECT_LT((ToolAt(*trajectory, "left", grasp.time_s) - actions[0].pick_position_m).norm(), 1e-3);
  EXPECT_LT((ToolAt(*trajectory, "left", release.time_s) - actions[0].place_position_m).norm(), 1e-3);
  // The idle right arm stays at its park configuration; both end parked.
  for (const Eigen::VectorXd& q : trajectory->positions) {
    EXPECT_LT((q.segment(6, 6) - planner_->park_joints(1)).norm(), 1e-9);
  }
  EXPECT_LT((trajectory->positions.back().segment(0, 6) - planner_->park_joints(0)).norm(), 1e-9);
  ExpectSafe(*trajectory, Checked(scene, actions));
}

TEST_F(MotionBuilderTest, APairPicksAndReleasesTogether) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  const std::vector<robot::BoxObstacle> scene = {red, blue};
  const std::vector<PickPlaceAction> actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
                                                Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))};
  std::unique_ptr<MotionBuilder> builder = Builder(planner_->options());
  ASSERT_NE(builder, nullptr);
  absl::StatusOr<DualArmTrajectory> trajectory =
      Build(*builder, Round({{"s1", "left"}, {"s2", "right"}}), actions, scene, ParkedStart());
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();

  const GripperEvent* left_grasp = Event(*trajectory, "s1", GripperAction::kGrasp);
  const GripperEvent* right_grasp = Event(*trajectory, "s2", GripperAction::kGrasp);
  const GripperEvent* left_release = Event(*trajectory, "s1", GripperAction::kRelease);
  const GripperEvent* right_release = Event(*trajectory, "s2", GripperAction::kRelease);
  ASSERT_TRUE(left_grasp != nullptr && right_grasp != nullptr && left_release != nullptr &&
              right_release != nullptr);
  EXPECT_EQ(left_grasp->arm, "left");
  EXPECT_EQ(right_grasp->arm, "right");
  EXPECT_EQ(left_grasp->time_s, right_grasp->time_s);
  EXPECT_EQ(left_release->time_s, right_release->time_s);
  EXPECT_LT((ToolAt(*trajectory, "right", right_grasp->time_s) - actions[1].pick_position_m).norm(), 1e-3);
  EXPECT_LT((ToolAt(*trajectory, "right", right_release->time_s) - actions[1].place_position_m).norm(), 1e-3);
  ExpectSafe(*trajectory, Checked(scene, actions));
}

TEST_F(MotionBuilderTest, AnUnavailableArmNeverMoves) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const std::vector<robot::BoxObstacle> scene = {red};
  const std::vector<PickPlaceAction> actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  Eigen::VectorXd start = ParkedStart();
  start[6] +=
      0.2;  // The right arm stopped off its park configuration; every round would park it if it could.
  std::unique_ptr<MotionBuilder> builder = Builder(planner_->options());
  ASSERT_NE(builder, nullptr);
  absl::StatusOr<DualArmTrajectory> trajectory =
      Build(*builder, Round({{"s1", "left"}}), actions, scene, start, {true, false});
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  for (const Eigen::VectorXd& q : trajectory->positions)
    EXPECT_EQ((q.segment(6, 6) - start.segment(6, 6)).norm(), 0.0);
  EXPECT_LT((trajectory->positions.back().segment(0, 6) - planner_->park_joints(0)).norm(), 1e-9);

  EXPECT_EQ(Build(*builder, Round({{"s1", "right"}}), actions, scene, start, {true, false}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(MotionBuilderTest, WithoutReturnToParkTheRoundEndsAboveThePlace) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const std::vector<robot::BoxObstacle> scene = {red};
  const std::vector<PickPlaceAction> actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  RoundPlannerOptions options = planner_->options();
  options.return_to_park = false;
  std::unique_ptr<MotionBuilder> builder = Builder(options);
  ASSERT_NE(builder, nullptr);
  absl::StatusOr<DualArmTrajectory> trajectory =
      Build(*builder, Round({{"s1", "left"}}), actions, scene, ParkedStart());
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  ASSERT_FALSE(trajectory->phases.empty());
  EXPECT_EQ(trajectory->phases.back().name, "retreat");
  const Eigen::Vector3d above_place =
      actions[0].place_position_m + Eigen::Vector3d(0.0, 0.0, planner_->options().approach_height_m);
  EXPECT_LT((ToolAt(*trajectory, "left", trajectory->duration_s()) - above_place).norm(), 1e-3);
}

// A crate whose top is above the release (the object goes into it): no obstacle as the place target, an
// obstacle of the place descent otherwise.
TEST_F(MotionBuilderTest, ThePlaceTargetIsNoObstacleButAnotherBoxThereFailsThePlaceDescentTyped) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  robot::BoxObstacle crate = Block("crate", 0.40, 0.20, 0.08);
  const std::vector<robot::BoxObstacle> scene = {red, crate};
  const Eigen::Vector3d inside(0.40, 0.20, 0.10);
  std::unique_ptr<MotionBuilder> builder = Builder(planner_->options());
  ASSERT_NE(builder, nullptr);

  const std::vector<PickPlaceAction> into = {Action("s1", red, inside, "crate")};
  absl::StatusOr<DualArmTrajectory> trajectory =
      Build(*builder, Round({{"s1", "left"}}), into, scene, ParkedStart());
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();

  const std::vector<PickPlaceAction> onto_other = {Action("s1", red, inside)};
  absl::StatusOr<DualArmTrajectory> blocked =
      Build(*builder, Round({{"s1", "left"}}), onto_other, scene, ParkedStart());
  ASSERT_FALSE(blocked.ok());
  EXPECT_EQ(blocked.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(blocked.status().message(), HasSubstr("place descent of left is not collision-free"));
  const std::optional<MotionFailure> failure = MotionFailureFromStatus(blocked.status());
  ASSERT_TRUE(failure.has_value());
  EXPECT_EQ(failure->subtask_id, "s1");
  EXPECT_EQ(failure->arm, "left");
  EXPECT_EQ(failure->phase, ActionPhase::kPlaceDescent);
  EXPECT_EQ(failure->against, Obstruction::kSceneObject);
  EXPECT_EQ(failure->obstacle, "crate");
}

TEST_F(MotionBuilderTest, AMalformedRoundIsInvalidNamingTheField) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const std::vector<PickPlaceAction> actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  std::unique_ptr<MotionBuilder> builder = Builder(planner_->options());
  ASSERT_NE(builder, nullptr);
  struct Case {
    ScheduledRound round;
    Eigen::VectorXd start;
    std::vector<bool> available;
    std::string field;
  };
  const std::vector<Case> cases = {
      {Round({}), ParkedStart(), {true, true}, "round.actions"},
      {Round({{"s1", "middle"}}), ParkedStart(), {true, true}, "round.actions[0].arm"},
      {Round({{"s1", "left"}, {"s1", "left"}}), ParkedStart(), {true, true}, "round.actions[1].arm"},
      {Round({{"s9", "left"}}), ParkedStart(), {true, true}, "round.actions[0].subtask_id"},
      {Round({{"s1", "left"}}), Eigen::VectorXd::Zero(6), {true, true}, "start"},
      {Round({{"s1", "left"}}), ParkedStart(), {true}, "available"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<DualArmTrajectory> trajectory =
        Build(*builder, c.round, actions, {red}, c.start, c.available);
    EXPECT_EQ(trajectory.status().code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_THAT(trajectory.status().message(), HasSubstr(c.field));
  }
}

TEST_F(MotionBuilderTest, CreateRefusesBadParkConfigurationsAndOptions) {
  EXPECT_THAT(MotionBuilder::Create(planning_cell_, planner_->options(), {planner_->park_joints(0)})
                  .status()
                  .message(),
              HasSubstr("park"));
  std::vector<Eigen::VectorXd> short_park = Park();
  short_park[1] = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(MotionBuilder::Create(planning_cell_, planner_->options(), short_park).status().code(),
            absl::StatusCode::kInvalidArgument);
  RoundPlannerOptions slow = planner_->options();
  slow.speed_scale = 0.0;
  EXPECT_THAT(MotionBuilder::Create(planning_cell_, slow, Park()).status().message(),
              HasSubstr("speed_scale"));
  EXPECT_EQ(MotionBuilder::Create(nullptr, planner_->options(), Park()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::coordinator
