// A single action whose motion runs into the parked other arm (issue 20, blocks-in-bowls evaluation seeds
// 3008 and 3172 of the benchmark's 200-seed range, walked open loop with testing::NextFamilyRound as the
// motion benchmark's BM_PlanEpisodesFamilies does, optimal, the service's 5 mm padding). There the left arm's
// place hover, solved without the other arm (it may move), reached across the parked right arm's link2, the
// right arm reached neither end, and the whole round failed: "move to place hover: goal configuration in
// collision: left/link3 - right/link2". PlanRound now solves such an action again on an IK branch and yaw
// clear of the parked arm (the typed failure says which arm, which end, against what) and, when none exists,
// reports the subtask in RoundPlan::unplannable instead of failing the round. Every trajectory is re-checked
// densely on the unpadded cell (arm-arm, table, static obstacles).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"
#include "services/coordinator/motion/testing/family_scenes.h"

namespace exs2d::coordinator {
namespace {

using testing::LoadCell;

class ParkedArmFamilyTest : public ::testing::TestWithParam<int> {};

// Every round of the episode plans (no round-level error) and it reaches its end; the round that used to
// fail runs the subtask that failed.
TEST_P(ParkedArmFamilyTest, EveryRoundPlansAndTheEpisodeEnds) {
  const int seed = GetParam();
  std::shared_ptr<const cell::CellModel> cell = LoadCell(0.005);
  RoundPlannerOptions options;
  options.joint.timeout_s = 2.0;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(cell, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  absl::StatusOr<testing::FamilyScene> scene =
      testing::MakeFamilyScene(**planner, "blocks-in-bowls", static_cast<uint64_t>(seed));
  ASSERT_TRUE(scene.ok()) << scene.status();
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      LoadCell(0.0)->MakeCollisionChecker();
  ASSERT_TRUE(checker.ok());
  for (int round = 0; round < 8 && !scene->finished(); ++round) {
    SCOPED_TRACE(absl::StrCat("seed ", seed, " round ", round));
    absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(scene->request);
    ASSERT_TRUE(plan.ok()) << plan.status();
    for (const UnplannableSubtask& left_out : plan->unplannable) ADD_FAILURE() << left_out.reason;
    ASSERT_FALSE(plan->round.actions.empty());
    const DualArmTrajectory& trajectory = plan->trajectory;
    for (size_t i = 1; i < trajectory.positions.size(); ++i) {
      const Eigen::VectorXd& p = trajectory.positions[i - 1];
      const Eigen::VectorXd& q = trajectory.positions[i];
      const int steps = std::max(1, static_cast<int>(std::ceil((q - p).cwiseAbs().maxCoeff() / 0.002)));
      for (int s = 0; s <= steps; ++s) {
        const Eigen::VectorXd x = p + (static_cast<double>(s) / steps) * (q - p);
        ASSERT_TRUE((*checker)->IsCollisionFree(x.data())) << "between waypoints " << i - 1 << " and " << i;
      }
    }
    scene = testing::NextFamilyRound(**planner, *scene, *plan);
    ASSERT_TRUE(scene.ok()) << scene.status();
  }
  EXPECT_TRUE(scene->finished()) << scene->request.done.size() << " of " << scene->request.subtasks.size();
}

INSTANTIATE_TEST_SUITE_P(BlocksInBowls, ParkedArmFamilyTest, ::testing::Values(3008, 3172));

}  // namespace
}  // namespace exs2d::coordinator
