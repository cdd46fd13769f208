// Relay legs and staggered pairs on first rounds of the real benchmark task families
// (testing/family_scenes.h, evaluation split). Blocks-in-bowls puts blocks and bowls anywhere on the table,
// so some subtasks have a pick only one arm reaches and a place only the other reaches; symmetric-letters
// releases every letter in one zone. Every first round must plan (a relay where no arm does the subtask end
// to end) unless a pick or place is out of every arm's reach, every relay point must be free of the scene's
// boxes and inside the workspace, and the counts are printed for the README (EXS2D_RELAY_SCENES=n scenes per
// family, default 6; EXS2D_RELAY_VERBOSE=1 lists the fallbacks).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "services/coordinator/motion/testing/family_scenes.h"

namespace exs2d::coordinator {
namespace {

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr ? std::string(root) + "/" : std::string()) + relative;
}

struct Counts {
  int scenes = 0;
  int planned = 0;
  int dual = 0;
  int relay = 0;
  int staggered = 0;
  int fallback = 0;
  int unreachable = 0;
  double seconds = 0.0;
};

TEST(RelayFamilySceneTest, FirstRoundsPlanWithRelaysAndStaggeredPairs) {
  absl::StatusOr<cell::CellConfig> config =
      cell::LoadCellConfigFile(SourcePath("deploy/cells/sim_default.yaml"));
  ASSERT_TRUE(config.ok()) << config.status();
  absl::StatusOr<std::unique_ptr<cell::CellModel>> model = cell::CellModel::Create(*config, {});
  ASSERT_TRUE(model.ok()) << model.status();
  std::shared_ptr<const cell::CellModel> cell(std::move(*model));
  RoundPlannerOptions options;
  options.joint.timeout_s = 5.0;  // Tests assert results, not speed.
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(cell, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  const int per_family =
      std::getenv("EXS2D_RELAY_SCENES") != nullptr ? std::atoi(std::getenv("EXS2D_RELAY_SCENES")) : 6;
  absl::StatusOr<std::vector<testing::FamilyScene>> scenes = testing::MakeFamilyScenes(**planner, per_family);
  ASSERT_TRUE(scenes.ok()) << scenes.status();
  std::map<std::string, Counts> counts;
  const cell::WorkspaceConfig& workspace = cell->config().workspace;
  for (const testing::FamilyScene& scene : *scenes) {
    SCOPED_TRACE(scene.family + " seed " + std::to_string(scene.seed));
    Counts& c = counts[scene.family];
    ++c.scenes;
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(scene.request);
    c.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(plan.ok()) << plan.status();
    // Only a subtask whose pick (or place) no arm reaches may be left out: a relay cannot help there.
    for (const UnplannableSubtask& left_out : plan->unplannable) {
      EXPECT_THAT(left_out.reason, ::testing::HasSubstr("no handoff either")) << left_out.subtask_id;
    }
    if (!plan->unplannable.empty()) ++c.unreachable;
    if (plan->round.actions.empty()) continue;
    ++c.planned;
    c.dual += plan->round.actions.size() == 2 ? 1 : 0;
    c.fallback += plan->single_arm_fallback ? 1 : 0;
    if (plan->single_arm_fallback && std::getenv("EXS2D_RELAY_VERBOSE") != nullptr) {
      std::printf("%s seed %d fallback: %s (%s@%s, planned %d rounds, bound %d)\n", scene.family.c_str(),
                  static_cast<int>(scene.seed), plan->reason.c_str(),
                  plan->round.actions[0].subtask_id.c_str(), plan->round.actions[0].arm.c_str(),
                  plan->planned_rounds, plan->lower_bound.with_pipelining());
      for (const PickPlaceAction& action : scene.request.actions) {
        std::printf("  %s pick (%.3f %.3f %.3f) place (%.3f %.3f %.3f) size (%.3f %.3f %.3f)\n",
                    action.subtask_id.c_str(), action.pick_position_m.x(), action.pick_position_m.y(),
                    action.pick_position_m.z(), action.place_position_m.x(), action.place_position_m.y(),
                    action.place_position_m.z(), action.held_size_m.x(), action.held_size_m.y(),
                    action.held_size_m.z());
      }
    }
    for (const ScheduledAction& action : plan->round.actions) {
      c.staggered += action.staggered ? 1 : 0;
      if (!action.relay()) continue;
      ++c.relay;
      ASSERT_EQ(plan->relay_actions.count(action.subtask_id), 1u);
      const PickPlaceAction& relay = plan->relay_actions.at(action.subtask_id);
      const Eigen::Vector3d& point = relay.place_position_m;
      EXPECT_TRUE(workspace.Contains(point.x(), point.y()));
      for (const robot::BoxObstacle& box : scene.request.scene_boxes) {
        if (box.name == relay.pick_object_id) continue;
        // The relay point (the object's top centre) never lies in another box's footprint.
        const Eigen::Vector3d local = box.pose_in_world.inverse() * point;
        EXPECT_FALSE(std::abs(local.x()) <= box.size_m.x() / 2 && std::abs(local.y()) <= box.size_m.y() / 2)
            << "relay point inside " << box.name;
      }
    }
  }
  for (const auto& [family, c] : counts) {
    std::printf(
        "%-22s scenes %2d planned %2d (dual %2d, relay legs %2d, staggered %2d, fallback %2d) unreachable "
        "%d, "
        "mean %.0f ms\n",
        family.c_str(), c.scenes, c.planned, c.dual, c.relay, c.staggered, c.fallback, c.unreachable,
        1000.0 * c.seconds / std::max(1, c.scenes));
  }
}

}  // namespace
}  // namespace exs2d::coordinator
