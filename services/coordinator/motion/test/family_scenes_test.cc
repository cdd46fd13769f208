// PlanRound on first rounds of the real benchmark task families (testing/family_scenes.h): every returned
// trajectory keeps both tool tips inside the cell's safety envelope at every waypoint and densely between
// waypoints (0.002 rad), with the arm gateway's own test (cell::ToolTipInsideEnvelope), stays collision-free
// against the cell (table, obstacles, other arm) on the unpadded model, and every ready subtask gets a plan.
#include "services/coordinator/motion/testing/family_scenes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/cell/safety_envelope.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::LoadCell;

TEST(FamilySceneTest, FirstRoundsOfEveryFamilyStayInsideTheSafetyEnvelope) {
  std::shared_ptr<const cell::CellModel> cell = LoadCell(0.0);
  RoundPlannerOptions options;
  options.joint.timeout_s = 5.0;  // Tests assert results, not speed.
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(cell, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  absl::StatusOr<std::vector<testing::FamilyScene>> scenes = testing::MakeFamilyScenes(**planner, 2);
  ASSERT_TRUE(scenes.ok()) << scenes.status();
  ASSERT_EQ(scenes->size(), 8u);
  // Arm-arm and arm-cell only: scene objects are touched on purpose and are covered by coordinator.motion.
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker = cell->MakeCollisionChecker();
  ASSERT_TRUE(checker.ok());
  const cell::CellConfig& config = cell->config();
  int planned = 0;
  for (const testing::FamilyScene& scene : *scenes) {
    SCOPED_TRACE(scene.family + " seed " + std::to_string(scene.seed));
    EXPECT_GT(scene.ready_subtasks, 0);
    absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(scene.request);
    if (!plan.ok()) {
      ADD_FAILURE() << plan.status();
      continue;
    }
    EXPECT_TRUE(plan->unplannable.empty()) << plan->unplannable.front().reason;
    ++planned;
    const DualArmTrajectory& trajectory = plan->trajectory;
    ASSERT_FALSE(trajectory.positions.empty());
    for (size_t i = 0; i < trajectory.positions.size(); ++i) {
      const Eigen::VectorXd& q = trajectory.positions[i];
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d tip = cell->arms()[k].ToolPoseInWorld(q.segment(6 * k, 6)).translation();
        ASSERT_TRUE(cell::ToolTipInsideEnvelope(config, tip))
            << cell->arms()[k].name << " waypoint " << i << ": "
            << cell::DescribeEnvelopeViolation(config, tip);
      }
      if (i == 0) continue;
      const Eigen::VectorXd& p = trajectory.positions[i - 1];
      const int steps = std::max(1, static_cast<int>(std::ceil((q - p).cwiseAbs().maxCoeff() / 0.002)));
      for (int s = 1; s < steps; ++s) {
        const Eigen::VectorXd x = p + (static_cast<double>(s) / steps) * (q - p);
        for (int k = 0; k < 2; ++k) {
          const Eigen::Vector3d tip = cell->arms()[k].ToolPoseInWorld(x.segment(6 * k, 6)).translation();
          ASSERT_TRUE(cell::ToolTipInsideEnvelope(config, tip))
              << cell->arms()[k].name << " between waypoints " << i - 1 << " and " << i << ": "
              << cell::DescribeEnvelopeViolation(config, tip);
        }
        ASSERT_TRUE((*checker)->IsCollisionFree(x.data())) << "between waypoints " << i - 1 << " and " << i;
      }
    }
  }
  EXPECT_EQ(planned, 8);
}

// Collision padding pads only arm-arm and arm-environment pairs (common/robot): with 5 and 10 mm, every round
// of the seed-7 demo tasks still plans, walking each episode open loop to its end (the 10 mm default used to
// leave blocks-in-bowls seed 7 without an accepted hover of the folded left arm).
TEST(FamilySceneTest, EveryRoundOfTheSeed7DemoTasksPlansWithPadding) {
  for (double padding_m : {0.0, 0.005, 0.01}) {
    std::shared_ptr<const cell::CellModel> cell = LoadCell(padding_m);
    RoundPlannerOptions options;
    options.joint.timeout_s = 5.0;
    absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(cell, options);
    ASSERT_TRUE(planner.ok()) << planner.status();
    for (const std::string family :
         {"blocks-in-bowls", "stack-blocks-in-zone", "symmetric-letters", "assemble-kit"}) {
      SCOPED_TRACE(family + " padding " + std::to_string(padding_m));
      absl::StatusOr<testing::FamilyScene> scene = testing::MakeFamilyScene(**planner, family, 7);
      ASSERT_TRUE(scene.ok()) << scene.status();
      const int max_rounds = 2 * static_cast<int>(scene->request.subtasks.size());
      while (!scene->finished() && scene->round < max_rounds) {
        absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(scene->request);
        ASSERT_TRUE(plan.ok()) << "round " << scene->round << ": " << plan.status();
        scene = testing::NextFamilyRound(**planner, *scene, *plan);
        ASSERT_TRUE(scene.ok()) << scene.status();
      }
      EXPECT_TRUE(scene->finished()) << "after " << scene->round << " rounds";
      // At most two subtasks per round.
      EXPECT_GE(2 * scene->round, static_cast<int>(scene->request.subtasks.size()));
    }
  }
}

}  // namespace
}  // namespace exs2d::coordinator
