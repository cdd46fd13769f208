// Oracle replay: every benchmark family's ground-truth pick-and-place actions, executed in the simulator
// with real physics and suction, must earn the full episode reward. This checks the task-to-simulator
// bridge (frames, sizes, colours) and that the simulated suction and placement are accurate enough for
// the families' tolerances.
#include "services/arm_gateway/backends/sim/sim_task_episode.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"
#include "services/arm_gateway/tasks/episode_evaluator.h"
#include "services/arm_gateway/tasks/oracle.h"

namespace exs2d::arm_gateway::sim {
namespace {

TEST(SimTaskEpisodeTest, ConvertsObjectsWithFramesColoursAndCollision) {
  tasks::Episode episode;
  tasks::TaskObject zone;
  zone.id = "zone";
  zone.movable = false;
  zone.rgb = {89, 169, 79};
  zone.pose = {0.3, 0.1, 0.5};
  tasks::GeometryBox marking;
  marking.center_m = Eigen::Vector3d(0.0, 0.0, 0.0005);
  marking.half_extents_m = Eigen::Vector3d(0.06, 0.06, 0.0005);
  marking.yaw_rad = 0.25;
  marking.collides = false;
  zone.boxes.push_back(marking);
  episode.objects.push_back(zone);
  auto objects = SimObjectsFromEpisode(episode);
  ASSERT_TRUE(objects.ok()) << objects.status();
  ASSERT_EQ(objects->size(), 1u);
  const SimObjectSpec& spec = (*objects)[0];
  EXPECT_FALSE(spec.movable);
  EXPECT_NEAR(spec.rgba[1], 169.0 / 255.0, 1e-12);
  EXPECT_NEAR(spec.pose.position_m.x(), 0.3, 1e-12);
  EXPECT_NEAR(spec.pose.orientation.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()))), 0.0, 1e-12);
  EXPECT_NEAR(spec.boxes[0].size_m.x(), 0.12, 1e-12);
  EXPECT_FALSE(spec.boxes[0].collides);

  episode.objects[0].rgb.r = 300;
  EXPECT_THAT(std::string(SimObjectsFromEpisode(episode).status().message()), ::testing::HasSubstr("objects[0].rgb"));
}

class OracleReplayTest : public ::testing::TestWithParam<std::string> {};

TEST_P(OracleReplayTest, GroundTruthActionsEarnTheFullReward) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  tasks::Workspace workspace;  // the cell's rectangle (deploy/cells/sim_default.yaml)
  auto episode = ResetWorldToTask(**world, GetParam(), 1, tasks::Split::kTrain, workspace);
  ASSERT_TRUE(episode.ok()) << episode.status();

  for (const domain::Subtask& subtask : episode->subtasks) {
    auto action = tasks::OracleActionFor(*episode, subtask.id, ObjectPoseMapOf((*world)->ObjectStates()));
    ASSERT_TRUE(action.ok()) << action.status();
    // The arm with the shorter worst-case reach; the other one if it cannot reach.
    auto reach = [&](const std::string& arm) {
      Eigen::Vector3d base = Eigen::Vector3d::Zero();
      for (const SimArmSpec& spec : config->arms) {
        if (spec.name == arm) base = spec.base_pose.position_m;
      }
      return std::max((action->pick_position_m - base).head<2>().norm(),
                      (action->place_position_m - base).head<2>().norm());
    };
    std::vector<std::string> arms = reach("left") <= reach("right") ? std::vector<std::string>{"left", "right"}
                                                                    : std::vector<std::string>{"right", "left"};
    absl::StatusOr<testing::PickPlacePlan> plan = absl::UnknownError("no arm");
    for (const std::string& arm : arms) {
      auto state = (*world)->GetArmState(arm);
      ASSERT_TRUE(state.ok());
      testing::PickPlaceOptions options;
      options.pick_yaw_rad = action->pick_yaw_rad;
      options.place_yaw_rad = action->place_yaw_rad;
      options.return_to_start = true;
      // Release 2 mm above the resting height, as a contact-triggered release would.
      plan = testing::MakePickPlace(*config, arm, state->positions_rad, action->pick_position_m,
                                    action->place_position_m + Eigen::Vector3d(0.0, 0.0, 0.002), options);
      if (plan.ok()) break;
    }
    ASSERT_TRUE(plan.ok()) << subtask.id << ": " << plan.status();
    RoundCommand command;
    command.trajectories.push_back(plan->trajectory);
    command.suction_events = plan->suction;
    bool gripped = false;
    auto result = (*world)->ExecuteRound(command, [&](const RoundProgress& p) {
      for (const ArmState& arm : p.arms) gripped |= arm.held_object_id == action->object_id;
    });
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_TRUE(gripped) << subtask.id << " never gripped " << action->object_id;
    EXPECT_TRUE(result->settled) << subtask.id;
    // The object ends where the oracle meant it to (suction keeps the grasp rigid; placing is accurate).
    auto placed = (*world)->GetObjectState(action->object_id);
    ASSERT_TRUE(placed.ok());
    const Eigen::Vector3d x_axis = placed->pose.orientation * Eigen::Vector3d::UnitX();
    const double yaw = std::atan2(x_axis.y(), x_axis.x());
    EXPECT_NEAR(placed->pose.position_m.x(), action->object_place_pose.x_m, 0.005) << subtask.id;
    EXPECT_NEAR(placed->pose.position_m.y(), action->object_place_pose.y_m, 0.005) << subtask.id;
    EXPECT_NEAR(std::remainder(yaw - action->object_place_pose.yaw_rad, 2.0 * M_PI), 0.0, 0.05) << subtask.id;
    EXPECT_NEAR(placed->pose.position_m.z(), action->object_place_z_m, 0.003) << subtask.id;
  }
  auto evaluation = tasks::EvaluateEpisode(*episode, ObjectPoseMapOf((*world)->ObjectStates()));
  ASSERT_TRUE(evaluation.ok()) << evaluation.status();
  std::string details;
  for (const tasks::ObjectGoalResult& r : evaluation->details) {
    details += r.object_id + " -> " + r.target_id + ": " + r.reason + "\n";
  }
  EXPECT_GE(evaluation->reward, tasks::kSuccessReward) << GetParam() << "\n" << details;
}

INSTANTIATE_TEST_SUITE_P(Families, OracleReplayTest,
                         ::testing::Values("stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters",
                                           "assemble-kit"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

}  // namespace
}  // namespace exs2d::arm_gateway::sim
