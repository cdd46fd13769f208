// The benchmark families on the parallel-gripper cell (deploy/cells/sim_gripper.yaml), walked open loop
// (testing::NextFamilyRound): every round plans, or reports each subtask it cannot do with its own reason.
// With the gripper's upright carry (max_carry_tilt_deg), 14 of these 20 episodes failed their whole round
// "move to place hover: rrt_connect found no collision-free path": the pre-place IK lay on the other wrist
// branch (joint 5 at +90 instead of -90 degrees, both top-down), which only a path through a horizontal tool
// joins. SolveAction now takes a pre-place solution whose straight joint path from the pre-pick stays
// upright.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>

#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"
#include "services/coordinator/motion/testing/family_scenes.h"

namespace exs2d::coordinator {
namespace {

TEST(GripperFamilyScenesTest, EveryRoundPlansOrNamesWhatItCannotDo) {
  // services/coordinator/config.yaml's collision_padding_m.
  std::shared_ptr<const cell::CellModel> cell = testing::LoadCell(0.005, "deploy/cells/sim_gripper.yaml");
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(cell, RoundPlannerOptions{});
  ASSERT_TRUE(planner.ok()) << planner.status();
  int rounds = 0, finished = 0;
  for (const std::string family : {"stack-blocks-in-zone", "blocks-in-bowls"}) {
    for (uint64_t seed = 1000; seed < 1010; ++seed) {
      absl::StatusOr<testing::FamilyScene> scene = testing::MakeFamilyScene(**planner, family, seed);
      ASSERT_TRUE(scene.ok()) << scene.status();
      for (int r = 0; r < 10 && !scene->finished(); ++r) {
        absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(scene->request);
        ++rounds;
        ASSERT_TRUE(plan.ok()) << family << " seed " << seed << " round " << r << ": " << plan.status();
        for (const UnplannableSubtask& subtask : plan->unplannable) EXPECT_FALSE(subtask.reason.empty());
        if (plan->round.actions.empty()) break;
        absl::StatusOr<testing::FamilyScene> next = testing::NextFamilyRound(**planner, *scene, *plan);
        ASSERT_TRUE(next.ok()) << next.status();
        scene = std::move(next);
      }
      finished += scene->finished();
    }
  }
  std::printf("gripper cell, open loop: %d rounds, %d of 20 episodes planned to the end\n", rounds, finished);
  EXPECT_GE(finished, 12) << "a regression in the gripper's grasps or upright transit";
}

}  // namespace
}  // namespace exs2d::coordinator
