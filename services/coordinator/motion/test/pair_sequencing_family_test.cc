// How a pair shares a round when the simple side-by-side motion collides, on first rounds of the real task
// families (testing/family_scenes.h, evaluation split, seeds 1000..1029, the benchmark's first seeds):
// - picks one after the other (ScheduledAction::picks_second): the second picker is parked while the first
//   grasps, and grasps only after it;
// - waits parked (waits_at_park): while the other arm releases, the waiting arm holds its object at its park
//   configuration;
// and every such trajectory stays collision-free between the arms and the cell on the unpadded model, checked
// densely (0.002 rad), with both grasps before any release of the pair's second place.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "services/coordinator/motion/test/motion_test_helpers.h"
#include "services/coordinator/motion/testing/family_scenes.h"

namespace exs2d::coordinator {
namespace {

using testing::LoadCell;

const GripperEvent* Event(const DualArmTrajectory& trajectory, const std::string& arm, GripperAction action) {
  for (const GripperEvent& event : trajectory.events) {
    if (event.arm == arm && event.action == action) return &event;
  }
  return nullptr;
}

bool AtJoints(const DualArmTrajectory& trajectory, int offset, double time_s, const Eigen::VectorXd& q) {
  return (trajectory.PositionAt(time_s).segment(offset, q.size()) - q).cwiseAbs().maxCoeff() < 1e-6;
}

TEST(PairSequencingFamilyTest, CollidingPicksGoOneAfterTheOtherAndBlockedWaitsHoldAtPark) {
  std::shared_ptr<const cell::CellModel> planning_cell = LoadCell(0.005);
  std::shared_ptr<const cell::CellModel> verifying_cell = LoadCell(0.0);
  RoundPlannerOptions options;
  options.joint.timeout_s = 5.0;  // Tests assert results, not speed.
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(planning_cell, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      verifying_cell->MakeCollisionChecker();
  ASSERT_TRUE(checker.ok()) << checker.status();
  int picks_second = 0;
  int waits_at_park = 0;
  for (const std::string family : {"stack-blocks-in-zone", "symmetric-letters", "blocks-in-bowls"}) {
    for (uint64_t seed = 1000; seed < 1030; ++seed) {
      SCOPED_TRACE(family + " seed " + std::to_string(seed));
      absl::StatusOr<testing::FamilyScene> scene = testing::MakeFamilyScene(**planner, family, seed);
      ASSERT_TRUE(scene.ok()) << scene.status();
      absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(scene->request);
      if (!plan.ok() || plan->round.actions.size() != 2) continue;
      const ScheduledAction* second = nullptr;
      const ScheduledAction* waiting = nullptr;
      for (const ScheduledAction& action : plan->round.actions) {
        if (action.picks_second) second = &action;
        if (action.waits_at_park) waiting = &action;
      }
      if (second == nullptr && waiting == nullptr) continue;
      const DualArmTrajectory& trajectory = plan->trajectory;
      auto other_arm = [&](const ScheduledAction& action) {
        return plan->round.actions[0].arm == action.arm ? plan->round.actions[1].arm
                                                        : plan->round.actions[0].arm;
      };
      auto offset_of = [&](const std::string& arm) {
        return arm == trajectory.arm_names[0] ? trajectory.joint_offsets[0] : trajectory.joint_offsets[1];
      };
      auto park_of = [&](const std::string& arm) {
        return (*planner)->park_joints(arm == planning_cell->arms()[0].name ? 0 : 1);
      };
      if (second != nullptr) {
        ++picks_second;
        const GripperEvent* first_grasp = Event(trajectory, other_arm(*second), GripperAction::kGrasp);
        const GripperEvent* second_grasp = Event(trajectory, second->arm, GripperAction::kGrasp);
        ASSERT_NE(first_grasp, nullptr);
        ASSERT_NE(second_grasp, nullptr);
        EXPECT_LT(first_grasp->time_s, second_grasp->time_s);
        EXPECT_TRUE(AtJoints(trajectory, offset_of(second->arm), first_grasp->time_s, park_of(second->arm)))
            << second->arm << " is not parked while " << other_arm(*second) << " grasps";
      }
      if (waiting != nullptr) {
        ++waits_at_park;
        const GripperEvent* release = Event(trajectory, other_arm(*waiting), GripperAction::kRelease);
        const GripperEvent* own_grasp = Event(trajectory, waiting->arm, GripperAction::kGrasp);
        const GripperEvent* own_release = Event(trajectory, waiting->arm, GripperAction::kRelease);
        ASSERT_NE(release, nullptr);
        ASSERT_NE(own_grasp, nullptr);
        ASSERT_NE(own_release, nullptr);
        EXPECT_LT(own_grasp->time_s, release->time_s);  // It holds its object while it waits.
        EXPECT_LT(release->time_s, own_release->time_s);
        EXPECT_TRUE(AtJoints(trajectory, offset_of(waiting->arm), release->time_s, park_of(waiting->arm)))
            << waiting->arm << " is not parked while " << other_arm(*waiting) << " releases";
      }
      for (size_t i = 1; i < trajectory.positions.size(); ++i) {
        const Eigen::VectorXd& p = trajectory.positions[i - 1];
        const Eigen::VectorXd& q = trajectory.positions[i];
        const int steps = std::max(1, static_cast<int>(std::ceil((q - p).cwiseAbs().maxCoeff() / 0.002)));
        for (int s = 0; s <= steps; ++s) {
          const Eigen::VectorXd x = p + (static_cast<double>(s) / steps) * (q - p);
          ASSERT_TRUE((*checker)->IsCollisionFree(x.data())) << "between waypoints " << i - 1 << " and " << i;
        }
      }
    }
  }
  std::printf("first rounds with picks one after the other: %d, with a wait at park: %d\n", picks_second,
              waits_at_park);
  EXPECT_GT(picks_second, 0);
  EXPECT_GT(waits_at_park, 0);
}

}  // namespace
}  // namespace exs2d::coordinator
