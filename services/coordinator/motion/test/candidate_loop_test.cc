// The candidate loop of PlanRound on the default simulated cell (deploy/cells/sim_default.yaml), with the
// real reach table, pair sequencer, scheduler and motion (RoundPlanner::PlanAssignment): the first candidate
// that plans is taken; a pair whose motion fails is refused and the round falls back to one arm saying why; a
// ready subtask whose motion fails on every arm is handed back as unplannable. The motion is planned in a
// scene with one box more than the reach table saw (a pillar over a place), so that the kinematics pass and
// the motion fails where the test wants it to. A stop check (the caller gone, its deadline passed) ends the
// loop between candidates.
#include "services/coordinator/motion/candidate_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::Action;
using testing::Block;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::Subtask;

class CandidateLoopTest : public testing::RoundPlannerFixture {
 protected:
  // Runs the loop for `actions` (all ready, independent) planned against `scene` plus `motion_extra`.
  absl::StatusOr<CandidateOutcome> Run(const std::vector<robot::BoxObstacle>& scene,
                                       const std::vector<PickPlaceAction>& actions,
                                       const std::vector<robot::BoxObstacle>& motion_extra = {},
                                       StopCheck stop = nullptr) {
    Eigen::VectorXd start(12);
    start << planner_->park_joints(0), planner_->park_joints(1);
    std::map<std::string, const PickPlaceAction*> by_id;
    for (const PickPlaceAction& action : actions) by_id[action.subtask_id] = &action;
    const std::vector<Eigen::VectorXd> park = {planner_->park_joints(0), planner_->park_joints(1)};
    absl::StatusOr<std::unique_ptr<ReachTable>> reach =
        ReachTable::Create(*planning_cell_, planner_->options(), park, start, {0, 6}, {0, 1}, scene, by_id);
    if (!reach.ok()) return reach.status();
    absl::StatusOr<std::unique_ptr<PairSequencer>> sequencer =
        PairSequencer::Create(*planning_cell_, **reach, park, planner_->options().stagger_distance_m, {}, {});
    if (!sequencer.ok()) return sequencer.status();
    SchedulingProblem problem;
    for (int k = 0; k < 2; ++k) {
      const cell::CellArm& arm = planning_cell_->arms()[k];
      problem.arms.push_back(SchedulingArm{arm.name, arm.ToolPoseInWorld(park[k]).translation(),
                                           arm.base_in_world.translation()});
    }
    std::set<std::string> ready;
    for (const PickPlaceAction& action : actions) {
      SchedulingTask task;
      task.id = action.subtask_id;
      task.pick_position_m = action.pick_position_m;
      task.place_position_m = action.place_position_m;
      task.reachable_by_arm = {(*reach)->Reaches(action.subtask_id, 0),
                               (*reach)->Reaches(action.subtask_id, 1)};
      problem.tasks.push_back(task);
      ready.insert(action.subtask_id);
    }
    problem.pair_feasible = [&sequencer = **sequencer](const PairAssignment& pair) {
      return sequencer.Feasible(pair);
    };
    std::vector<robot::BoxObstacle> motion_scene = scene;
    motion_scene.insert(motion_scene.end(), motion_extra.begin(), motion_extra.end());
    const std::vector<ArmJointState> arms = ParkedArms();
    RoundMotionFn motion = [&](const ScheduledRound& round, const std::vector<PickPlaceAction>& executed,
                               const KinematicsLookup&) {
      ++motion_calls_;
      return planner_->PlanAssignment(round, executed, arms, motion_scene);
    };
    CandidateLoop loop(*planning_cell_, planner_->options(), **reach, **sequencer, problem, actions, ready,
                       motion, std::move(stop));
    return loop.Run();
  }

  // A tall box standing at `place`, reaching far above any hover.
  static robot::BoxObstacle Pillar(const Eigen::Vector3d& place) {
    robot::BoxObstacle pillar;
    pillar.name = "pillar";
    pillar.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(place.x(), place.y(), 0.2), 0.0);
    pillar.size_m = Eigen::Vector3d(0.06, 0.06, 0.4);
    return pillar;
  }

  int motion_calls_ = 0;  // Motion queries made by the last Run.
};

TEST_F(CandidateLoopTest, TheFirstCandidateThatPlansIsTaken) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  absl::StatusOr<CandidateOutcome> outcome =
      Run({red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
                        Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_FALSE(outcome->unplannable.has_value());
  EXPECT_EQ(outcome->plan.round.actions.size(), 2u);
  EXPECT_FALSE(outcome->plan.single_arm_fallback);
  EXPECT_TRUE(outcome->plan.rejected_pairs.empty());
  EXPECT_EQ(outcome->plan.planned_rounds, 1);
  EXPECT_FALSE(outcome->plan.trajectory.positions.empty());
}

TEST_F(CandidateLoopTest, APairWhoseMotionFailsIsRefusedAndOneArmRunsSayingWhy) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  const Eigen::Vector3d blocked_place(0.40, -0.20, 0.05);
  absl::StatusOr<CandidateOutcome> outcome = Run(
      {red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)), Action("s2", blue, blocked_place)},
      {Pillar(blocked_place)});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_FALSE(outcome->unplannable.has_value());
  ASSERT_EQ(outcome->plan.round.actions.size(), 1u);
  EXPECT_EQ(outcome->plan.round.actions[0].subtask_id, "s1");
  EXPECT_TRUE(outcome->plan.single_arm_fallback);
  ASSERT_FALSE(outcome->plan.rejected_pairs.empty());
  EXPECT_THAT(outcome->plan.rejected_pairs[0], HasSubstr("+"));
  EXPECT_THAT(outcome->plan.reason, HasSubstr("no pair could be motion-planned"));
  EXPECT_THAT(outcome->plan.reason, HasSubstr("pillar"));
}

TEST_F(CandidateLoopTest, AReadySubtaskWhoseMotionFailsOnEveryArmIsHandedBack) {
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.10);
  const Eigen::Vector3d blocked_place(0.40, -0.05, 0.05);
  absl::StatusOr<CandidateOutcome> outcome =
      Run({blue}, {Action("s2", blue, blocked_place)}, {Pillar(blocked_place)});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  ASSERT_TRUE(outcome->unplannable.has_value());
  EXPECT_EQ(outcome->unplannable->subtask_id, "s2");
  ASSERT_TRUE(outcome->unplannable->failure.has_value());
  EXPECT_EQ(outcome->unplannable->failure->subtask_id, "s2");
  EXPECT_THAT(outcome->unplannable->reason, HasSubstr("no motion for ready subtask \"s2\""));
}

TEST_F(CandidateLoopTest, ACallerWhoHasGoneAwayGetsNoFurtherCandidateNamingThoseTried) {
  // The pair fails against the pillar; without the stop the loop would go on to a single action.
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  const Eigen::Vector3d blocked_place(0.40, -0.20, 0.05);
  int asked = 0;
  absl::StatusOr<CandidateOutcome> outcome = Run(
      {red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)), Action("s2", blue, blocked_place)},
      {Pillar(blocked_place)}, [&asked] {
        return ++asked == 1 ? absl::OkStatus() : absl::CancelledError("the caller cancelled the call");
      });
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().code(), absl::StatusCode::kCancelled);
  EXPECT_THAT(outcome.status().message(), HasSubstr("the caller cancelled the call"));
  EXPECT_THAT(outcome.status().message(), HasSubstr("candidates tried: s"));
  EXPECT_THAT(outcome.status().message(), HasSubstr("pillar"));
  EXPECT_EQ(motion_calls_, 1);
  EXPECT_EQ(asked, 2);
}

TEST_F(CandidateLoopTest, ADeadlineAlreadyPassedPlansNothing) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  absl::StatusOr<CandidateOutcome> outcome =
      Run({red}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))}, {},
          [] { return absl::DeadlineExceededError("the call's deadline passed"); });
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(outcome.status().message(), Not(HasSubstr("candidates tried")));
  EXPECT_EQ(motion_calls_, 0);
}

}  // namespace
}  // namespace exs2d::coordinator
