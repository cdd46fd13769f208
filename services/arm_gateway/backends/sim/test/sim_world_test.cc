#include "services/arm_gateway/backends/sim/sim_world.h"

#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/sim_world_registry.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

namespace exs2d::arm_gateway::sim {
namespace {

using ::testing::HasSubstr;

class SimWorldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = testing::DefaultCellConfig();
    ASSERT_TRUE(config.ok()) << config.status();
    config_ = *config;
  }
  std::unique_ptr<SimWorld> MakeWorld() {
    auto world = SimWorld::Create(config_);
    EXPECT_TRUE(world.ok()) << world.status();
    return world.ok() ? *std::move(world) : nullptr;
  }
  SimWorldConfig config_;
};

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

double TiltRad(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d z = q * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(z.z(), -1.0, 1.0));
}

TEST_F(SimWorldTest, StartsAtHomeAndReportsArms) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  std::vector<ArmState> arms = world->ArmStates();
  ASSERT_EQ(arms.size(), 2u);
  EXPECT_EQ(arms[0].name, "left");
  EXPECT_LT(MaxAbsDiff(arms[0].positions_rad, testing::UprightJoints()), 1e-12);
  // Upright: flange at (0, 0.141, 0.835) in the base frame with its z axis along +y; the tip is 0.10 m
  // further along it.
  EXPECT_NEAR(arms[0].tool_pose.position_m.x(), 0.0, 1e-3);
  EXPECT_NEAR(arms[0].tool_pose.position_m.y(), 0.25 + 0.141 + 0.10, 1e-3);
  EXPECT_NEAR(arms[0].tool_pose.position_m.z(), 0.835, 1e-3);
  EXPECT_NEAR(arms[1].tool_pose.position_m.y(), -0.25 + 0.141 + 0.10, 1e-3);
  std::vector<SimArmInfo> infos = world->ArmInfos();
  EXPECT_THAT(infos[1].joint_names, ::testing::ElementsAre("joint1", "joint2", "joint3", "joint4", "joint5", "joint6"));
}

TEST_F(SimWorldTest, ArmTracksJointTrajectory) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  const std::vector<double> mid = {0.4, -1.2, 0.9, -1.4, -1.2, 0.3};
  const std::vector<double> goal = {-0.3, -0.8, 1.6, -2.3, -1.57, -0.5};
  RoundCommand command;
  command.trajectories.push_back({"right", {{1.0, mid}, {2.0, goal}}});
  double max_mid_error = 0.0;
  auto result = world->ExecuteRound(command, [&](const RoundProgress& p) {
    if (std::abs(p.round_time_s - 1.0) < 1e-6) max_mid_error = MaxAbsDiff(p.arms[1].positions_rad, mid);
  });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->settled);
  EXPECT_FALSE(result->stopped);
  EXPECT_NEAR(result->motion_time_s, 2.0, 1e-9);
  EXPECT_NEAR(result->settle_time_s, result->duration_s - 2.0, 1e-9);
  EXPECT_LT(MaxAbsDiff(result->arms[1].positions_rad, goal), 2e-3);
  // While moving at ~0.8 rad/s the feed-forward keeps the lag small.
  EXPECT_LT(max_mid_error, 0.05);
  // The left arm was not commanded and held its pose.
  EXPECT_LT(MaxAbsDiff(result->arms[0].positions_rad, testing::UprightJoints()), 2e-3);
}

TEST_F(SimWorldTest, SuctionPicksCarriesAndReleasesBlock) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->Reset({testing::MakeBlock("block", 0.30, 0.20, 0.0)}, 1).ok());
  const Eigen::Vector3d pick(0.30, 0.20, 0.04);
  const Eigen::Vector3d place(0.38, 0.30, 0.04);
  auto plan = testing::MakePickPlace(config_, "left", testing::UprightJoints(), pick, place);
  ASSERT_TRUE(plan.ok()) << plan.status();
  RoundCommand command;
  command.trajectories.push_back(plan->trajectory);
  command.suction_events = plan->suction;
  bool held_while_carrying = false;
  auto result = world->ExecuteRound(command, [&](const RoundProgress& p) {
    if (p.arms[0].held_object_id == "block") held_while_carrying = true;
  });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(held_while_carrying);
  EXPECT_TRUE(result->settled);
  EXPECT_EQ(result->arms[0].held_object_id, "");
  auto block = world->GetObjectState("block");
  ASSERT_TRUE(block.ok());
  EXPECT_NEAR(block->pose.position_m.x(), place.x(), 0.005);
  EXPECT_NEAR(block->pose.position_m.y(), place.y(), 0.005);
  EXPECT_NEAR(block->pose.position_m.z(), 0.02, 0.003);
  EXPECT_LT(TiltRad(block->pose.orientation), 0.05);
}

// Issue 15 point 3: a parallel gripper holds a block by friction only (no weld). The pick-and-place runs as
// consecutive rounds cut at every waypoint between the grasp and the release (each cut is a hard stop and
// start: the worst accelerations of a piecewise-linear trajectory); at each cut the block's pose in the tool
// frame is what it was just after the grasp, within 4 mm and 0.03 rad (measured: it creeps about 0.1-0.2 mm
// per segment, 2.6 mm and 0.018 rad at most over the 13 cuts: MuJoCo's soft contacts, even with the no-slip
// solver), and at the end it rests at the place within 5 mm.
TEST_F(SimWorldTest, ParallelGripperPicksCarriesAndPlacesABlockByFrictionAlone) {
  auto gripper_config = testing::GripperCellConfig();
  ASSERT_TRUE(gripper_config.ok()) << gripper_config.status();
  config_ = *gripper_config;
  ASSERT_TRUE(config_.arms[0].has_parallel_gripper);
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->Reset({testing::MakeBlock("block", 0.30, 0.20, 0.0, 0.04, 0.03)}, 1).ok());
  const double grasp_depth = 0.015;  // deploy/cells/sim_gripper.yaml
  const Eigen::Vector3d pick(0.30, 0.20, 0.04 - grasp_depth);
  const Eigen::Vector3d place(0.38, 0.32, 0.04 - grasp_depth + 0.002);
  auto plan = testing::MakePickPlace(config_, "left", testing::UprightJoints(), pick, place);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->suction.size(), 2u);
  const double grasp_time = plan->suction[0].time_s;
  const double release_time = plan->suction[1].time_s;

  // Rounds: [0, grasp + first waypoint after it], then one per later waypoint before the release, then the
  // rest.
  std::vector<double> cuts;
  for (const JointWaypoint& w : plan->trajectory.waypoints) {
    if (w.time_s > grasp_time + 1e-9 && w.time_s < release_time - 1e-9) cuts.push_back(w.time_s);
  }
  ASSERT_GE(cuts.size(), 2u);
  cuts.push_back(1e9);
  double from = -1.0;
  std::vector<Eigen::Isometry3d> block_in_tool;
  bool closed_while_held = false;
  for (double cut : cuts) {
    RoundCommand command;
    ArmTrajectory part{"left", {}};
    for (const JointWaypoint& w : plan->trajectory.waypoints) {
      if (w.time_s > from + 1e-9 && w.time_s <= cut + 1e-9)
        part.waypoints.push_back({w.time_s - std::max(from, 0.0), w.positions_rad});
    }
    if (part.waypoints.empty()) continue;
    command.trajectories.push_back(part);
    for (const SuctionEvent& e : plan->suction) {
      if (e.time_s > from + 1e-9 && e.time_s <= cut + 1e-9)
        command.suction_events.push_back({e.time_s - std::max(from, 0.0), e.arm, e.on});
    }
    auto result = world->ExecuteRound(command, [&](const RoundProgress& p) {
      closed_while_held |= p.arms[0].suction_on && p.arms[0].held_object_id == "block";
    });
    ASSERT_TRUE(result.ok()) << result.status();
    from = cut;
    if (cut > 1e8) break;
    auto block = world->GetObjectState("block");
    ASSERT_TRUE(block.ok());
    const ArmState arm = world->ArmStates()[0];
    EXPECT_EQ(arm.held_object_id, "block") << "at t = " << cut;
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    tool.translation() = arm.tool_pose.position_m;
    tool.linear() = arm.tool_pose.orientation.toRotationMatrix();
    Eigen::Isometry3d object = Eigen::Isometry3d::Identity();
    object.translation() = block->pose.position_m;
    object.linear() = block->pose.orientation.toRotationMatrix();
    block_in_tool.push_back(tool.inverse() * object);
  }
  EXPECT_TRUE(closed_while_held);
  ASSERT_GE(block_in_tool.size(), 2u);
  // Just after the grasp the block hangs between the finger tips: its centre 2 cm below its top, the tips
  // 1.5 cm below it, so the centre is 0.5 cm beyond the tool frame along the tool z axis (out of the
  // gripper).
  EXPECT_NEAR(block_in_tool[0].translation().z(), 0.005, 0.002);
  for (size_t i = 1; i < block_in_tool.size(); ++i) {
    const double slip = (block_in_tool[i].translation() - block_in_tool[0].translation()).norm();
    const double turn =
        Eigen::AngleAxisd(block_in_tool[0].linear().transpose() * block_in_tool[i].linear()).angle();
    std::printf("cut %zu: block slipped %.2f mm, turned %.4f rad in the grasp\n", i, 1000 * slip, turn);
    EXPECT_LT(slip, 0.004) << "cut " << i;
    EXPECT_LT(turn, 0.03) << "cut " << i;
  }
  auto block = world->GetObjectState("block");
  ASSERT_TRUE(block.ok());
  EXPECT_NEAR(block->pose.position_m.x(), place.x(), 0.005);
  EXPECT_NEAR(block->pose.position_m.y(), place.y(), 0.005);
  EXPECT_NEAR(block->pose.position_m.z(), 0.02, 0.003);
  EXPECT_LT(TiltRad(block->pose.orientation), 0.05);
  const ArmState arm = world->ArmStates()[0];
  EXPECT_EQ(arm.held_object_id, "");
  EXPECT_FALSE(arm.suction_on);
}

// Without a weld nothing holds a block the fingers do not pinch: closing on air and lifting leaves it behind.
TEST_F(SimWorldTest, ParallelGripperClosedBesideABlockDoesNotLiftIt) {
  auto gripper_config = testing::GripperCellConfig();
  ASSERT_TRUE(gripper_config.ok()) << gripper_config.status();
  config_ = *gripper_config;
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->Reset({testing::MakeBlock("block", 0.30, 0.20, 0.0)}, 1).ok());
  // Tool 8 cm beside the block, tips at the grasp height: the fingers close on nothing.
  auto plan = testing::MakePickPlace(config_, "left", testing::UprightJoints(),
                                     Eigen::Vector3d(0.30, 0.12, 0.025), Eigen::Vector3d(0.38, 0.32, 0.025));
  ASSERT_TRUE(plan.ok()) << plan.status();
  RoundCommand command;
  command.trajectories.push_back(plan->trajectory);
  command.suction_events = plan->suction;
  bool ever_held = false;
  auto result = world->ExecuteRound(
      command, [&](const RoundProgress& p) { ever_held |= !p.arms[0].held_object_id.empty(); });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_FALSE(ever_held);
  auto block = world->GetObjectState("block");
  ASSERT_TRUE(block.ok());
  EXPECT_NEAR(block->pose.position_m.x(), 0.30, 0.003);
  EXPECT_NEAR(block->pose.position_m.y(), 0.20, 0.003);
}

// Places `mover` with the tip `offset_m` (along +x) off the centre of `base`'s top face, one level up.
absl::StatusOr<ObjectState> StackWithOffset(SimWorld& world, const SimWorldConfig& config, double offset_m) {
  const std::vector<SimObjectSpec> objects = {testing::MakeBlock("base", 0.32, 0.30, 0.0),
                                              testing::MakeBlock("mover", 0.25, 0.15, 0.0)};
  absl::Status reset = world.Reset(objects, 3);
  if (!reset.ok()) return reset;
  // Release 5 mm above the stack level, as a contact-less place would.
  auto plan = testing::MakePickPlace(config, "left", testing::UprightJoints(), Eigen::Vector3d(0.25, 0.15, 0.04),
                                     Eigen::Vector3d(0.32 + offset_m, 0.30, 0.085));
  if (!plan.ok()) return plan.status();
  RoundCommand command;
  command.trajectories.push_back(plan->trajectory);
  command.suction_events = plan->suction;
  auto result = world.ExecuteRound(command);
  if (!result.ok()) return result.status();
  if (!result->settled) return absl::InternalError("did not settle");
  return world.GetObjectState("mover");
}

TEST_F(SimWorldTest, CentredPlaceOnAStackStaysStacked) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  auto mover = StackWithOffset(*world, config_, 0.0);
  ASSERT_TRUE(mover.ok()) << mover.status();
  EXPECT_NEAR(mover->pose.position_m.z(), 0.06, 0.004);
  EXPECT_NEAR(mover->pose.position_m.x(), 0.32, 0.006);
  EXPECT_LT(TiltRad(mover->pose.orientation), 0.1);
}

TEST_F(SimWorldTest, OffCentreReleaseOnAStackDoesNotStayStacked) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  // 3 cm off a 4 cm block: the centre of mass is 1 cm beyond the supporting edge.
  auto mover = StackWithOffset(*world, config_, 0.03);
  ASSERT_TRUE(mover.ok()) << mover.status();
  const bool at_stack_level = std::abs(mover->pose.position_m.z() - 0.06) < 0.005;
  const bool upright = TiltRad(mover->pose.orientation) < 0.2;
  EXPECT_FALSE(at_stack_level && upright) << "z " << mover->pose.position_m.z() << " tilt "
                                          << TiltRad(mover->pose.orientation);
  auto base = world->GetObjectState("base");
  ASSERT_TRUE(base.ok());
}

TEST_F(SimWorldTest, StopFlagHaltsMotionWithinOneControlPeriod) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  std::vector<double> goal = testing::UprightJoints();
  goal[0] = 1.5;
  RoundCommand command;
  command.trajectories.push_back({"left", {{3.0, goal}}});
  std::atomic<bool> stop{false};
  double stop_requested_at = -1.0;
  auto result = world->ExecuteRound(
      command,
      [&](const RoundProgress& p) {
        if (p.round_time_s >= 1.0 && stop_requested_at < 0.0) {
          stop_requested_at = p.round_time_s;
          stop = true;
        }
      },
      &stop);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->stopped);
  // The stop is seen within one control period; the arm then brakes to rest.
  EXPECT_LE(result->duration_s - result->stop_to_rest_s - stop_requested_at, config_.physics.control_period_s + 1e-9);
  const double j1_at_stop = result->arms[0].positions_rad[0];
  EXPECT_NEAR(j1_at_stop, 0.5, 0.05);  // halfway through a third of the ramp
  // The arm holds where it stopped instead of resuming the trajectory.
  auto hold = world->ExecuteRound(RoundCommand{});
  ASSERT_TRUE(hold.ok()) << hold.status();
  EXPECT_NEAR(hold->arms[0].positions_rad[0], j1_at_stop, 0.01);
}

TEST_F(SimWorldTest, StopLatchHaltsARunningRoundAndRefusesNewOnesUntilCleared) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  std::vector<double> goal = testing::UprightJoints();
  goal[0] = 1.5;
  RoundCommand command;
  command.trajectories.push_back({"left", {{3.0, goal}}});
  // The latch is set from the progress callback: the same path another thread's LatchStop takes.
  auto result = world->ExecuteRound(command, [&](const RoundProgress& p) {
    if (p.round_time_s >= 1.0) world->LatchStop();
  });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->stopped);
  EXPECT_LT(result->arms[0].positions_rad[0], 0.6);
  EXPECT_TRUE(world->stop_latched());
  EXPECT_EQ(world->ExecuteRound(command).status().code(), absl::StatusCode::kFailedPrecondition);
  world->ClearStopLatch();
  auto resumed = world->ExecuteRound(command);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_FALSE(resumed->stopped);
  EXPECT_NEAR(resumed->arms[0].positions_rad[0], 1.5, 2e-3);
}

// "Stop always wins": both arms moving at about 90% of their joint speed limit are stopped mid-motion; they
// brake to rest within 100 ms of simulated time, report zero velocities, and stay where they stopped.
TEST_F(SimWorldTest, StopBrakesBothArmsToRestWithin100MsAndTheyStayThere) {
  for (const bool latch : {false, true}) {
    SCOPED_TRACE(latch ? "e-stop latch" : "stop flag");
    auto world = MakeWorld();
    ASSERT_NE(world, nullptr);
    RoundCommand command;
    for (const std::string arm : {"left", "right"}) {
      std::vector<double> goal = testing::UprightJoints();
      goal[0] = arm == "left" ? 1.7 : -1.7;  // 1.7 rad in 1 s: 1.7 rad/s (limit 1.88)
      goal[1] += 0.5;
      command.trajectories.push_back({arm, {{0.001, testing::UprightJoints()}, {1.0, goal}}});
    }
    std::atomic<bool> stop{false};
    double fastest_before_stop = 0.0;
    auto result = world->ExecuteRound(
        command,
        [&](const RoundProgress& p) {
          if (p.round_time_s < 0.5) return;
          for (const ArmState& arm : p.arms) {
            for (double v : arm.velocities_rad_per_s) fastest_before_stop = std::max(fastest_before_stop, std::abs(v));
          }
          if (latch) {
            world->LatchStop();
          } else {
            stop = true;
          }
        },
        &stop);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_TRUE(result->stopped);
    EXPECT_GT(fastest_before_stop, 1.5);
    EXPECT_GT(result->stop_to_rest_s, 0.0);
    EXPECT_LE(result->stop_to_rest_s, 0.1);
    for (const ArmState& arm : world->ArmStates()) {
      EXPECT_FALSE(arm.moving) << arm.name;
      for (double v : arm.velocities_rad_per_s) EXPECT_EQ(v, 0.0) << arm.name << ": stale velocity after the stop";
    }
    // Nothing drifts afterwards: an empty round (after clearing the latch) leaves every joint where it was.
    const std::vector<ArmState> stopped = world->ArmStates();
    world->ClearStopLatch();
    auto hold = world->ExecuteRound(RoundCommand{});
    ASSERT_TRUE(hold.ok()) << hold.status();
    for (size_t a = 0; a < stopped.size(); ++a) {
      EXPECT_LT(MaxAbsDiff(hold->arms[a].positions_rad, stopped[a].positions_rad), 2e-3) << stopped[a].name;
    }
  }
}

// State reads do not wait for a running round: a reader thread sees the arm moving (moving = true, joints
// changing) while the round runs. The round's progress callback waits for the reader with the world busy,
// so a read that needed the world's lock would time out here.
TEST_F(SimWorldTest, ArmStateReadsSeeTheArmMovingDuringARound) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  std::vector<double> goal = testing::UprightJoints();
  goal[0] = 1.0;
  RoundCommand command;
  command.trajectories.push_back({"left", {{2.0, goal}}});
  absl::Notification saw_moving, saw_joints_change;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    std::vector<double> first;
    while (!done.load()) {
      auto state = world->GetArmState("left");
      if (!state.ok() || !state->moving) continue;
      if (first.empty()) {
        first = state->positions_rad;
        saw_moving.Notify();
      } else if (MaxAbsDiff(state->positions_rad, first) > 0.05 && !saw_joints_change.HasBeenNotified()) {
        saw_joints_change.Notify();
      }
    }
  });
  bool first_wait = true, second_wait = true;
  auto result = world->ExecuteRound(command, [&](const RoundProgress& p) {
    if (p.round_time_s >= 0.5 && first_wait) {
      first_wait = false;
      EXPECT_TRUE(saw_moving.WaitForNotificationWithTimeout(absl::Seconds(20))) << "reader blocked by the round";
    }
    if (p.round_time_s >= 1.5 && second_wait) {
      second_wait = false;
      EXPECT_TRUE(saw_joints_change.WaitForNotificationWithTimeout(absl::Seconds(20))) << "joints never changed";
    }
  });
  done = true;
  reader.join();
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_FALSE(second_wait);
  auto after = world->GetArmState("left");
  ASSERT_TRUE(after.ok());
  EXPECT_FALSE(after->moving);
  EXPECT_NEAR(after->positions_rad[0], 1.0, 2e-3);
}

// Fault injection: after one completed round, the next round moving "right" faults it halfway; it drops the
// block it carries, the left arm completes, and the fault stays until Reset.
TEST_F(SimWorldTest, InjectedFaultStopsTheArmDropsItsObjectAndPersistsUntilReset) {
  SimWorldConfig config = config_;
  config.fault_injection.arm = "right";
  config.fault_injection.after_rounds = 1;
  auto created = SimWorld::Create(config);
  ASSERT_TRUE(created.ok()) << created.status();
  SimWorld& world = **created;
  ASSERT_TRUE(world.Reset({testing::MakeBlock("block", 0.30, -0.20, 0.0)}, 1).ok());
  std::vector<double> left_goal = testing::UprightJoints();
  left_goal[0] = 0.5;
  RoundCommand left_only;
  left_only.trajectories.push_back({"left", {{1.0, left_goal}}});
  auto first = world.ExecuteRound(left_only);  // round 1 completes; "right" did not move in it
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_FALSE(first->arms[1].faulted);

  auto plan = testing::MakePickPlace(config, "right", testing::UprightJoints(), Eigen::Vector3d(0.30, -0.20, 0.04),
                                     Eigen::Vector3d(0.38, -0.05, 0.04));
  ASSERT_TRUE(plan.ok()) << plan.status();
  RoundCommand both;
  both.trajectories.push_back({"left", {{0.001, left_goal}, {1.0, testing::UprightJoints()}}});
  both.trajectories.push_back(plan->trajectory);
  both.suction_events = plan->suction;
  bool carried = false;
  auto second = world.ExecuteRound(both, [&](const RoundProgress& p) { carried |= p.arms[1].held_object_id == "block"; });
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(carried);
  const ArmState& right = second->arms[1];
  EXPECT_TRUE(right.faulted);
  EXPECT_THAT(right.fault_reason, HasSubstr("injected fault"));
  EXPECT_EQ(right.held_object_id, "");
  EXPECT_FALSE(right.suction_on);
  EXPECT_FALSE(second->arms[0].faulted);
  EXPECT_LT(MaxAbsDiff(second->arms[0].positions_rad, testing::UprightJoints()), 2e-3) << "left completed";
  // Halfway through its trajectory the right arm was carrying the block: it lies far from the place point.
  auto block = world.GetObjectState("block");
  ASSERT_TRUE(block.ok());
  EXPECT_GT((block->pose.position_m.head<2>() - Eigen::Vector2d(0.38, -0.05)).norm(), 0.02);
  EXPECT_LT(block->pose.position_m.z(), 0.05) << "dropped onto the table";

  auto state = world.GetArmState("right");
  ASSERT_TRUE(state.ok());
  EXPECT_TRUE(state->faulted);
  RoundCommand right_only;
  right_only.trajectories.push_back({"right", {{1.0, testing::UprightJoints()}}});
  EXPECT_EQ(world.ExecuteRound(right_only).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_TRUE(world.ExecuteRound(left_only).ok()) << "the other arm goes on";
  ASSERT_TRUE(world.Reset({}, 1).ok());
  EXPECT_FALSE(world.GetArmState("right")->faulted);
  EXPECT_TRUE(world.ExecuteRound(right_only).ok());

  config.fault_injection.arm = "middle";
  auto bad = SimWorld::Create(config);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("fault_injection.arm"));
}

TEST_F(SimWorldTest, RejectsMalformedCommandsNamingTheField) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  const std::vector<double> q = testing::UprightJoints();
  auto expect_invalid = [&](const RoundCommand& command, const std::string& field) {
    auto result = world->ExecuteRound(command);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_THAT(std::string(result.status().message()), HasSubstr(field));
  };
  // An unknown arm is NOT_FOUND (issue 17 point 10: the code every gateway RPC gives it), still naming the
  // field.
  RoundCommand unknown;
  unknown.trajectories.push_back({"middle", {{1.0, q}}});
  auto missing = world->ExecuteRound(unknown);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("trajectories[0].arm"));
  RoundCommand short_point;
  short_point.trajectories.push_back({"left", {{1.0, {0.0, 0.0}}}});
  expect_invalid(short_point, "trajectories[0].waypoints[0].positions_rad");
  RoundCommand backwards;
  backwards.trajectories.push_back({"left", {{1.0, q}, {1.0, q}}});
  expect_invalid(backwards, "trajectories[0].waypoints[1].time_s");
  RoundCommand beyond_limit;
  std::vector<double> bad = q;
  bad[2] = 2.7;  // joint3 limit is 150 deg = 2.618 rad
  beyond_limit.trajectories.push_back({"left", {{1.0, bad}}});
  expect_invalid(beyond_limit, "trajectories[0].waypoints[0].positions_rad[2]");
  RoundCommand bad_event;
  bad_event.suction_events.push_back({-1.0, "left", true});
  expect_invalid(bad_event, "suction_events[0].time_s");
  RoundCommand too_long;
  too_long.trajectories.push_back({"left", {{1e6, q}}});
  expect_invalid(too_long, "max_round_duration_s");
}

// Runs a fixed two-arm round on a fresh world and returns the final joints of both arms.
std::vector<double> RunReferenceRound(SimWorld& world, double j1_target) {
  std::vector<double> goal = testing::UprightJoints();
  goal[0] = j1_target;
  goal[1] = -1.2;
  RoundCommand command;
  command.trajectories.push_back({"left", {{0.8, goal}}});
  goal[0] = -j1_target;
  command.trajectories.push_back({"right", {{0.8, goal}}});
  auto result = world.ExecuteRound(command);
  EXPECT_TRUE(result.ok()) << result.status();
  std::vector<double> out;
  if (!result.ok()) return out;
  for (const ArmState& arm : result->arms) out.insert(out.end(), arm.positions_rad.begin(), arm.positions_rad.end());
  return out;
}

TEST_F(SimWorldTest, TwoWorldsStepInParallelThreadsIndependently) {
  SimWorldRegistry registry;
  auto id_a = registry.CreateWorld(config_);
  auto id_b = registry.CreateWorld(config_, "b");
  ASSERT_TRUE(id_a.ok() && id_b.ok());
  EXPECT_EQ(*id_b, "b");
  EXPECT_EQ(registry.CreateWorld(config_, "b").status().code(), absl::StatusCode::kAlreadyExists);
  auto world_a = registry.GetWorld(*id_a);
  auto world_b = registry.GetWorld(*id_b);
  ASSERT_TRUE(world_a.ok() && world_b.ok());
  ASSERT_TRUE((*world_a)->Reset({testing::MakeBlock("x", 0.3, 0.0, 0.0)}, 1).ok());
  std::vector<double> final_a;
  std::vector<double> final_b;
  std::thread thread_a([&] { final_a = RunReferenceRound(**world_a, 0.6); });
  std::thread thread_b([&] { final_b = RunReferenceRound(**world_b, -0.4); });
  thread_a.join();
  thread_b.join();

  // Sequential runs on fresh worlds give bit-identical results: the parallel worlds did not interact.
  auto fresh_a = MakeWorld();
  auto fresh_b = MakeWorld();
  ASSERT_TRUE(fresh_a->Reset({testing::MakeBlock("x", 0.3, 0.0, 0.0)}, 1).ok());
  EXPECT_EQ(final_a, RunReferenceRound(*fresh_a, 0.6));
  EXPECT_EQ(final_b, RunReferenceRound(*fresh_b, -0.4));
  EXPECT_NEAR(final_a[0], 0.6, 2e-3);
  EXPECT_NEAR(final_b[0], -0.4, 2e-3);

  EXPECT_TRUE(registry.DeleteWorld(*id_a).ok());
  EXPECT_EQ(registry.GetWorld(*id_a).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(registry.DeleteWorld(*id_a).code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(registry.WorldIds(), ::testing::ElementsAre("b"));
}

TEST_F(SimWorldTest, ResetRejectsBadObjectsAndKeepsThePreviousEpisode) {
  auto world = MakeWorld();
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->Reset({testing::MakeBlock("a", 0.3, 0.0, 0.0)}, 1).ok());
  SimObjectSpec bad = testing::MakeBlock("b", 0.3, 0.1, 0.0);
  bad.friction = -1.0;
  absl::Status status = world->Reset({bad}, 2);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("objects[0].friction"));
  EXPECT_TRUE(world->GetObjectState("a").ok());
  EXPECT_EQ(world->GetObjectState("b").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace exs2d::arm_gateway::sim
