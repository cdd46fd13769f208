#include "services/arm_gateway/backends/elephant/round_timeline.h"

#include "gtest/gtest.h"

namespace exs2d::arm_gateway::elephant {
namespace {

Eigen::VectorXd Joints(double value) { return Eigen::VectorXd::Constant(2, value); }

ArmMotion Motion(const std::string& arm, std::vector<std::pair<double, double>> points) {
  ArmMotion motion;
  motion.arm = arm;
  for (const auto& [t, q] : points) motion.waypoints.push_back({t, Joints(q)});
  return motion;
}

TEST(SpeedMappingTest, ScalesToFullSpeedAndClamps) {
  SpeedMapping mapping;
  mapping.full_scale_joint_speed_rad_per_s = 2.0;
  EXPECT_EQ(mapping.SpeedArgFor(1.0), 1000);
  EXPECT_EQ(mapping.SpeedArgFor(2.0), 2000);
  EXPECT_EQ(mapping.SpeedArgFor(5.0), 2000);
  EXPECT_EQ(mapping.SpeedArgFor(0.0), 1);
  EXPECT_EQ(mapping.SpeedArgFor(0.0011), 2);  // Rounds up: never slower than planned.
  EXPECT_DOUBLE_EQ(mapping.JointSpeedAt(500), 0.5);
}

TEST(RoundTimelineTest, MergesTimesAndInterpolatesTheOtherArm) {
  SpeedMapping mapping;
  mapping.full_scale_joint_speed_rad_per_s = 2.0;
  auto timeline = RoundTimeline::Build(
      {Motion("a", {{0.0, 0.0}, {1.0, 1.0}}), Motion("b", {{0.0, 0.0}, {0.5, 0.2}, {2.0, 0.2}})}, 2, mapping);
  ASSERT_TRUE(timeline.ok()) << timeline.status();
  const auto& steps = timeline->steps();
  ASSERT_EQ(steps.size(), 4u);  // t = 0, 0.5, 1.0, 2.0
  EXPECT_DOUBLE_EQ(steps[1].time_s, 0.5);
  EXPECT_FALSE(steps[0].moves[0]);
  EXPECT_FALSE(steps[0].moves[1]);
  // Arm a is interpolated at b's waypoint time.
  EXPECT_TRUE(steps[1].moves[0]);
  EXPECT_DOUBLE_EQ(steps[1].targets[0][0], 0.5);
  EXPECT_EQ(steps[1].speed_args[0], 1000);  // 0.5 rad in 0.5 s = 1 rad/s of 2.
  EXPECT_EQ(steps[1].speed_args[1], 400);   // 0.2 rad in 0.5 s.
  // Arm b holds from 0.5 to 2.0: nothing sent.
  EXPECT_FALSE(steps[2].moves[1]);
  EXPECT_TRUE(steps[2].moves[0]);
  // Arm a holds after its last waypoint.
  EXPECT_FALSE(steps[3].moves[0]);
  EXPECT_DOUBLE_EQ(steps[3].targets[0][0], 1.0);
}

TEST(RoundTimelineTest, GripperEventsLandOnTheirTimeAndAddSteps) {
  ArmMotion motion = Motion("a", {{0.0, 0.0}, {1.0, 1.0}});
  motion.gripper_actions = {{0.0, false}, {0.25, true}, {1.0, false}};
  auto timeline = RoundTimeline::Build({motion}, 2, SpeedMapping{});
  ASSERT_TRUE(timeline.ok()) << timeline.status();
  const auto& steps = timeline->steps();
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].suction[0], std::vector<bool>({false}));
  EXPECT_DOUBLE_EQ(steps[1].time_s, 0.25);
  EXPECT_DOUBLE_EQ(steps[1].targets[0][0], 0.25);
  EXPECT_EQ(steps[1].suction[0], std::vector<bool>({true}));
  EXPECT_EQ(steps[2].suction[0], std::vector<bool>({false}));
}

TEST(RoundTimelineTest, RejectsBadTrajectoriesNamingTheField) {
  auto empty = RoundTimeline::Build({ArmMotion{"a", {}, {}, "", "", ""}}, 2, SpeedMapping{});
  EXPECT_EQ(empty.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(empty.status().message().find("arms[0].waypoints"), std::string::npos);

  auto unordered = RoundTimeline::Build({Motion("a", {{0.0, 0.0}, {0.0, 1.0}})}, 2, SpeedMapping{});
  EXPECT_EQ(unordered.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unordered.status().message().find("waypoints[1].time_s"), std::string::npos);

  ArmMotion wrong_size = Motion("a", {{0.0, 0.0}});
  wrong_size.waypoints[0].positions_rad = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(RoundTimeline::Build({wrong_size}, 2, SpeedMapping{}).status().code(),
            absl::StatusCode::kInvalidArgument);

  ArmMotion not_finite = Motion("a", {{0.0, 0.0}});
  not_finite.waypoints[0].positions_rad[1] = std::nan("");
  EXPECT_EQ(RoundTimeline::Build({not_finite}, 2, SpeedMapping{}).status().code(),
            absl::StatusCode::kInvalidArgument);

  ArmMotion gripper = Motion("a", {{0.0, 0.0}, {1.0, 1.0}});
  gripper.gripper_actions = {{0.5, true}, {0.2, false}};
  auto out_of_order = RoundTimeline::Build({gripper}, 2, SpeedMapping{});
  EXPECT_NE(out_of_order.status().message().find("gripper_actions[1]"), std::string::npos);
}

}  // namespace
}  // namespace exs2d::arm_gateway::elephant
