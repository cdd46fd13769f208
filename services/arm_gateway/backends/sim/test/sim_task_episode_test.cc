// Oracle replay (issue 3 item 14): every benchmark family's ground-truth DAG, executed in the simulator with
// real physics and suction by a scripted oracle (simulator ground truth, top-down IK, straight joint motions,
// one arm at a time), must earn the full episode reward on 20 seeds per family and split. This checks the
// task-to-simulator bridge (frames, sizes, colours) and that the simulated suction and placement are accurate
// enough for the families' tolerances.
#include "services/arm_gateway/backends/sim/sim_task_episode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"
#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/oracle.h"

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

// The scripted oracle. For each subtask in the DAG's listed (topological) order it reads the objects' true
// poses, asks tasks::OracleActionFor where to pick and place, and runs one single-arm pick-and-place round
// (sim_test_util's MakePickPlace: branch-consistent IK columns, straight descents, a high transit). The arm
// is the one with the shorter reach that can plan it. When neither arm reaches both the pick and the place
// (the workspace's outer thirds are single-arm, see docs/reachability.png), the object is handed over: the
// arm that reaches the pick puts it down at a free relay point in the band both arms reach, and the other
// arm takes it from there (closed loop: the second leg picks the object where it actually lies).
class Oracle {
 public:
  Oracle(const SimWorldConfig& config, SimWorld& world, const tasks::Episode& episode)
      : config_(config), world_(world), episode_(episode) {}

  // Parallel grippers (issue 15 point 3): the tips go grasp_depth_m below the oracle's suction point (on the
  // object's top face) at the pick and the place, and the fingers close across the object's narrow side (the
  // pick and place yaw turned by 90 degrees when the object is wider along the closing direction, tool x).
  void UseParallelGripper(double grasp_depth_m) { grasp_depth_m_ = grasp_depth_m; }

  // Runs every subtask; returns a per-subtask log of what happened (for failure messages). The members of a
  // simultaneity group run together, one per arm, in one round (RunGroup).
  std::string Run() {
    std::string log;
    std::set<std::string> done_groups;
    for (const domain::Subtask& subtask : episode_.subtasks) {
      if (subtask.simultaneity_group.empty()) {
        log += RunSubtask(subtask.id);
      } else if (done_groups.insert(subtask.simultaneity_group).second) {
        log += RunGroup(subtask.simultaneity_group);
      }
    }
    return log;
  }

  // The group's two members in one synchronized round (testing::MakeDualCarry): the member whose grip lies
  // farther toward +y goes to the arm whose base does.
  std::string RunGroup(const std::string& group) {
    std::vector<tasks::OracleAction> actions;
    for (const domain::Subtask& subtask : episode_.subtasks) {
      if (subtask.simultaneity_group != group) continue;
      auto action = tasks::OracleActionFor(episode_, subtask.id, ObjectPoseMapOf(world_.ObjectStates()));
      if (!action.ok()) return absl::StrCat(group, ": no oracle action: ", action.status().message(), "\n");
      actions.push_back(*action);
    }
    if (actions.size() != 2 || config_.arms.size() != 2)
      return absl::StrCat(group, ": FAILED not two members\n");
    std::sort(actions.begin(), actions.end(), [](const tasks::OracleAction& a, const tasks::OracleAction& b) {
      return a.pick_position_m.y() > b.pick_position_m.y();
    });
    std::vector<const SimArmSpec*> arms = {&config_.arms[0], &config_.arms[1]};
    std::sort(arms.begin(), arms.end(), [](const SimArmSpec* a, const SimArmSpec* b) {
      return a->base_pose.position_m.y() > b->base_pose.position_m.y();
    });
    std::vector<testing::CarryLeg> legs;
    for (int k = 0; k < 2; ++k) {
      auto state = world_.GetArmState(arms[k]->name);
      if (!state.ok()) return absl::StrCat(group, ": ", state.status().message(), "\n");
      const tasks::TaskObject* object = tasks::FindObject(episode_, actions[k].object_id);
      legs.push_back({arms[k]->name, state->positions_rad, actions[k].pick_position_m,
                      actions[k].place_position_m + kReleaseLift, actions[k].pick_yaw_rad,
                      actions[k].place_yaw_rad, object != nullptr && object->suction_pivots});
    }
    // A cloth is folded, not carried: the corners rise 1 cm and swing over on an 8 cm arc (a straight 8 cm
    // lift at the near edge would drag the cloth toward the arms, cloth_probe_test.cc).
    const tasks::TaskObject* object = tasks::FindObject(episode_, actions[0].object_id);
    const bool fold = object != nullptr && object->cloth_count > 0;
    auto plan =
        fold ? testing::MakeDualCarry(config_, legs, 0.01, 0.8, 0.08) : testing::MakeDualCarry(config_, legs);
    if (!plan.ok()) return absl::StrCat(group, ": FAILED no dual plan: ", plan.status().message(), "\n");
    RoundCommand command;
    command.trajectories = plan->trajectories;
    command.suction_events = plan->suction;
    // A fold moves no object frame to a pose (the reward reads the corners).
    return Check(group, actions[0], {legs[0].arm, legs[1].arm}, command, /*check_place=*/!fold);
  }

  // The object's width along a world direction (its boxes' footprint projected on it).
  double WidthAlong(const tasks::TaskObject& object, double object_yaw, double direction_yaw) const {
    const Eigen::Vector2d u(std::cos(direction_yaw), std::sin(direction_yaw));
    double low = 1e9, high = -1e9;
    for (const tasks::GeometryBox& box : object.boxes) {
      if (!box.collides) continue;
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          const Eigen::Vector2d corner =
              box.center_m.head<2>() +
              Eigen::Rotation2Dd(box.yaw_rad) *
                  Eigen::Vector2d(sx * box.half_extents_m.x(), sy * box.half_extents_m.y());
          const double along = (Eigen::Rotation2Dd(object_yaw) * corner).dot(u);
          low = std::min(low, along);
          high = std::max(high, along);
        }
      }
    }
    return high - low;
  }

  void AdjustForGripper(tasks::OracleAction* action) const {
    if (grasp_depth_m_ <= 0.0) return;
    const tasks::TaskObject* object = tasks::FindObject(episode_, action->object_id);
    auto state = world_.GetObjectState(action->object_id);
    if (object == nullptr || !state.ok()) return;
    const double yaw = tasks::YawOf(state->pose.orientation);
    if (WidthAlong(*object, yaw, action->pick_yaw_rad) >
        WidthAlong(*object, yaw, action->pick_yaw_rad + M_PI_2) + 1e-6) {
      action->pick_yaw_rad += M_PI_2;
      action->place_yaw_rad += M_PI_2;
    }
  }

  std::string RunSubtask(const std::string& subtask_id) {
    auto action = tasks::OracleActionFor(episode_, subtask_id, ObjectPoseMapOf(world_.ObjectStates()));
    if (!action.ok()) return absl::StrCat(subtask_id, ": no oracle action: ", action.status().message(), "\n");
    AdjustForGripper(&*action);
    std::string failures;
    for (const std::string& arm : ArmsByReach(*action)) {
      auto plan = Plan(arm, action->pick_position_m, action->pick_yaw_rad,
                       action->place_position_m + kReleaseLift, action->place_yaw_rad);
      if (plan.ok()) return Execute(subtask_id, *action, arm, *plan);
      absl::StrAppend(&failures, " ", arm, ": ", plan.status().message(), ";");
    }
    return Relay(subtask_id, *action, failures);
  }

  std::string Relay(const std::string& subtask_id, const tasks::OracleAction& action, const std::string& failures) {
    auto object = world_.GetObjectState(action.object_id);
    if (!object.ok()) return absl::StrCat(subtask_id, ": ", object.status().message(), "\n");
    const double grasp_height = action.pick_position_m.z() - object->pose.position_m.z();
    const std::vector<Eigen::Vector2d> candidates = RelayCandidates(action.object_id);
    for (const Eigen::Vector2d& relay : candidates) {
      // The object moves by (relay - its frame) and keeps its yaw; the cup keeps its grasp on it.
      const Eigen::Vector2d shift = relay - object->pose.position_m.head<2>();
      const Eigen::Vector3d relay_tip(action.pick_position_m.x() + shift.x(), action.pick_position_m.y() + shift.y(),
                                      grasp_height);
      for (const std::string& giver : ArmsByReach(action)) {
        const std::string taker = giver == config_.arms[0].name ? config_.arms[1].name : config_.arms[0].name;
        auto leg1 = Plan(giver, action.pick_position_m, action.pick_yaw_rad, relay_tip + kReleaseLift,
                         action.pick_yaw_rad);
        if (!leg1.ok()) continue;
        auto leg2 = Plan(taker, relay_tip, action.pick_yaw_rad, action.place_position_m + kReleaseLift,
                         action.place_yaw_rad);
        if (!leg2.ok()) continue;
        std::string log = Execute(subtask_id + " (relay leg)", action, giver, *leg1, /*check_place=*/false);
        // Final leg, closed loop: pick the object where the relay leg actually left it.
        auto final_action = tasks::OracleActionFor(episode_, subtask_id, ObjectPoseMapOf(world_.ObjectStates()));
        if (!final_action.ok()) return log + subtask_id + ": " + std::string(final_action.status().message()) + "\n";
        AdjustForGripper(&*final_action);
        auto plan = Plan(taker, final_action->pick_position_m, final_action->pick_yaw_rad,
                         final_action->place_position_m + kReleaseLift, final_action->place_yaw_rad);
        if (!plan.ok()) return log + subtask_id + ": final leg: " + std::string(plan.status().message()) + "\n";
        return log + Execute(subtask_id + " (final leg)", *final_action, taker, *plan);
      }
    }
    return absl::StrCat(subtask_id, ": FAILED no arm, and none of ", candidates.size(),
                        " free relay points works:", failures, "\n");
  }

  absl::StatusOr<testing::PickPlacePlan> Plan(const std::string& arm, const Eigen::Vector3d& pick, double pick_yaw,
                                              const Eigen::Vector3d& place, double place_yaw) {
    auto state = world_.GetArmState(arm);
    if (!state.ok()) return state.status();
    testing::PickPlaceOptions options;
    options.pick_yaw_rad = pick_yaw;
    options.place_yaw_rad = place_yaw;
    options.return_to_start = true;
    const Eigen::Vector3d depth(0.0, 0.0, grasp_depth_m_);
    return testing::MakePickPlace(config_, arm, state->positions_rad, pick - depth, place - depth, options);
  }

  // Arms ordered by their horizontal reach to the place point: placing among already placed objects is where
  // an outstretched wrist sweeps through its neighbours (kit holes 7 cm apart), so the arm nearer the place
  // goes first.
  std::vector<std::string> ArmsByReach(const tasks::OracleAction& action) const {
    std::vector<std::pair<double, std::string>> arms;
    for (const SimArmSpec& spec : config_.arms) {
      const Eigen::Vector3d& base = spec.base_pose.position_m;
      arms.push_back({(action.place_position_m - base).head<2>().norm(), spec.name});
    }
    std::sort(arms.begin(), arms.end());
    std::vector<std::string> names;
    for (const auto& arm : arms) names.push_back(arm.second);
    return names;
  }

  // Footprint radius of an object (object frame origin to its farthest box corner, xy).
  double Radius(const std::string& id) const {
    const tasks::TaskObject* object = tasks::FindObject(episode_, id);
    double radius = 0.0;
    if (object == nullptr) return radius;
    for (const tasks::GeometryBox& box : object->boxes) {
      radius = std::max(radius, box.center_m.head<2>().norm() + box.half_extents_m.head<2>().norm());
    }
    return radius;
  }

  // Free points of the two-arm band around y = 0, nearest the band's centre first: the moved object's
  // footprint keeps 1 cm from every other object's footprint (fixtures included). Points that either arm
  // cannot reach fail at planning.
  std::vector<Eigen::Vector2d> RelayCandidates(const std::string& moved_id) const {
    const double moved_radius = Radius(moved_id);
    std::vector<Eigen::Vector2d> free;
    const tasks::Workspace& w = episode_.workspace;
    for (double y = -0.22; y <= 0.2201; y += 0.02) {
      for (double x = w.x_min_m + moved_radius; x <= w.x_max_m - moved_radius + 1e-9; x += 0.02) {
        bool clear = true;
        for (const ObjectState& other : world_.ObjectStates()) {
          if (other.id == moved_id) continue;
          clear &= (other.pose.position_m.head<2>() - Eigen::Vector2d(x, y)).norm() >
                   moved_radius + Radius(other.id) + 0.01;
        }
        if (clear) free.push_back(Eigen::Vector2d(x, y));
      }
    }
    const Eigen::Vector2d centre(0.5 * (w.x_min_m + w.x_max_m), 0.0);
    std::stable_sort(free.begin(), free.end(), [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a - centre).norm() < (b - centre).norm();
    });
    // The nearest few: farther ones are no likelier to work, and each costs two plans.
    if (free.size() > 12) free.resize(12);
    return free;
  }

  // Runs one pick-and-place round and describes what went wrong (empty when nothing did).
  std::string Execute(const std::string& label, const tasks::OracleAction& action, const std::string& arm,
                      const testing::PickPlacePlan& plan, bool check_place = true) {
    RoundCommand command;
    command.trajectories.push_back(plan.trajectory);
    command.suction_events = plan.suction;
    return Check(label, action, {arm}, command, check_place);
  }

  // Runs the round in which `arms` move `action`'s object and describes what went wrong.
  std::string Check(const std::string& label, const tasks::OracleAction& action,
                    const std::vector<std::string>& arms, const RoundCommand& command,
                    bool check_place = true) {
    const std::string arm = absl::StrJoin(arms, "+");
    const std::vector<ObjectState> before = world_.ObjectStates();
    std::set<std::string> gripped;
    std::string wrong_grip;
    auto result = world_.ExecuteRound(command, [&](const RoundProgress& p) {
      for (const ArmState& state : p.arms) {
        if (std::find(arms.begin(), arms.end(), state.name) == arms.end() || state.held_object_id.empty())
          continue;
        if (state.held_object_id == action.object_id) {
          gripped.insert(state.name);
        } else {
          wrong_grip = state.held_object_id;
        }
      }
    });
    if (!result.ok()) return absl::StrCat(label, ": round failed: ", result.status().message(), "\n");
    std::string problems;
    if (gripped.size() != arms.size()) absl::StrAppend(&problems, " never gripped ", action.object_id, ";");
    if (!wrong_grip.empty()) absl::StrAppend(&problems, " gripped ", wrong_grip, ";");
    if (!result->settled) absl::StrAppend(&problems, " did not settle;");
    auto placed = world_.GetObjectState(action.object_id);
    if (check_place && placed.ok()) {
      // The object ends where the oracle meant it to (suction keeps the grasp rigid; placing is accurate).
      const Eigen::Vector3d& p = placed->pose.position_m;
      const double dx = p.x() - action.object_place_pose.x_m;
      const double dy = p.y() - action.object_place_pose.y_m;
      const double dz = p.z() - action.object_place_z_m;
      const double dyaw = std::remainder(tasks::YawOf(placed->pose.orientation) - action.object_place_pose.yaw_rad,
                                         2.0 * M_PI);
      if (std::hypot(dx, dy) > 0.005 || std::abs(dz) > 0.003 || std::abs(dyaw) > 0.05) {
        absl::StrAppend(&problems, absl::StrFormat(" placed off by (%.4f, %.4f, %.4f) m, yaw %.3f rad;", dx, dy,
                                                   dz, dyaw));
      }
    }
    // Nothing else moved: the arm's links and the carried object touch the scene like real ones.
    const std::vector<ObjectState> after = world_.ObjectStates();
    for (size_t k = 0; k < after.size() && k < before.size(); ++k) {
      if (after[k].id == action.object_id || !after[k].movable) continue;
      if (absl::StartsWith(after[k].id, action.object_id + "#")) continue;  // a corner of the cloth folded
      const tasks::TaskObject* object = tasks::FindObject(episode_, after[k].id);
      if (object != nullptr && object->support_id == action.object_id) continue;  // carried along (a payload)
      const double moved = (after[k].pose.position_m - before[k].pose.position_m).norm();
      if (moved > 0.02) absl::StrAppend(&problems, absl::StrFormat(" knocked %s by %.3f m;", after[k].id, moved));
    }
    return problems.empty() ? "" : absl::StrCat(label, " [", arm, "]:", problems, "\n");
  }

  // Released 2 mm above the resting height, as a contact-triggered release would.
  const Eigen::Vector3d kReleaseLift{0.0, 0.0, 0.002};
  const SimWorldConfig& config_;
  SimWorld& world_;
  const tasks::Episode& episode_;
  double grasp_depth_m_ = 0.0;  // 0: suction
};

// Seeds 1..N per family and split: EXS2D_ORACLE_SEEDS (ctest arm_gateway.sim_oracle_replay_* sets 20; the
// unit run arm_gateway.sim_tasks replays seed 1 only, in seconds).
int SeedsPerCase() {
  const char* value = std::getenv("EXS2D_ORACLE_SEEDS");
  const int seeds = value != nullptr ? std::atoi(value) : 1;
  return seeds > 0 ? seeds : 1;
}

// EXS2D_ORACLE_FIRST_SEED=k skips seeds below k (to look at one failing episode; default 1).
int FirstSeed() {
  const char* value = std::getenv("EXS2D_ORACLE_FIRST_SEED");
  const int seed = value != nullptr ? std::atoi(value) : 1;
  return seed > 0 ? seed : 1;
}

// Issue 3's bar: reward >= 0.99 in at least 95% of the episodes, every family.
constexpr double kRequiredSuccessRate = 0.95;

struct ReplayCase {
  std::string family;
  tasks::Split split;
};

void PrintTo(const ReplayCase& c, std::ostream* os) { *os << c.family << " (" << tasks::SplitName(c.split) << ")"; }

class OracleReplayTest : public ::testing::TestWithParam<ReplayCase> {};

TEST_P(OracleReplayTest, GroundTruthDagEarnsTheFullReward) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  const tasks::Workspace workspace = tasks::kDefaultCellWorkspace;
  const int seeds = SeedsPerCase();
  int successes = 0;
  int clean = 0;
  std::string failures;
  for (int seed = FirstSeed(); seed <= seeds; ++seed) {
    auto episode = ResetWorldToTask(**world, GetParam().family, seed, GetParam().split, workspace);
    ASSERT_TRUE(episode.ok()) << episode.status();
    Oracle oracle(*config, **world, *episode);
    const std::string log = oracle.Run();
    auto evaluation = tasks::EvaluateEpisode(*episode, ObjectPoseMapOf((*world)->ObjectStates()));
    ASSERT_TRUE(evaluation.ok()) << evaluation.status();
    clean += log.empty() ? 1 : 0;
    if (evaluation->reward >= tasks::kSuccessReward) {
      ++successes;
      continue;
    }
    absl::StrAppend(&failures, "seed ", seed, ": reward ", evaluation->reward, "\n", log);
    for (const tasks::ObjectGoalResult& r : evaluation->details) {
      if (!r.satisfied) absl::StrAppend(&failures, "  goal ", r.object_id, " -> ", r.target_id, ": ", r.reason, "\n");
    }
  }
  const int episodes = seeds - FirstSeed() + 1;
  const double rate = static_cast<double>(successes) / std::max(episodes, 1);
  std::printf("oracle replay %s (%s): %d/%d episodes with reward >= %.2f, %d/%d with every action within 5 mm "
              "and 0.05 rad and nothing knocked\n",
              GetParam().family.c_str(), std::string(tasks::SplitName(GetParam().split)).c_str(), successes, episodes,
              tasks::kSuccessReward, clean, episodes);
  RecordProperty("successes", successes);
  EXPECT_GE(rate + 1e-9, kRequiredSuccessRate) << failures;
}

// Regression for MuJoCo 2.2.2's box-box collider (mujoco_model.cc): on assemble-kit train seed 8 it returned
// contact points 0.13-0.22 m deep between the seated red ring and the kit plate during subtask s3, which
// launched the ring out of its hole. With those points dropped the whole DAG earns the full reward and no
// action knocks another object.
TEST(OracleReplayRegressionTest, KitPieceStaysSeatedOnAssembleKitTrainSeed8) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  auto episode =
      ResetWorldToTask(**world, "assemble-kit", 8, tasks::Split::kTrain, tasks::kDefaultCellWorkspace);
  ASSERT_TRUE(episode.ok()) << episode.status();
  Oracle oracle(*config, **world, *episode);
  const std::string log = oracle.Run();
  EXPECT_EQ(log, "");
  auto evaluation = tasks::EvaluateEpisode(*episode, ObjectPoseMapOf((*world)->ObjectStates()));
  ASSERT_TRUE(evaluation.ok()) << evaluation.status();
  EXPECT_GE(evaluation->reward, tasks::kSuccessReward);
}

// Physics decides that the tray needs both arms: one arm carrying it by one handle (the single-arm oracle's
// pick-and-place) lets it hang from the pivoting cup with its far end on the table, and the tilt slides the
// block out of the tray's middle, so one arm alone earns at most half.
TEST(TwoArmFamilyPhysicsTest, OneArmAloneTipsTheTrayAndSpillsItsBlock) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  auto episode =
      ResetWorldToTask(**world, "carry-tray-to-stand", 2, tasks::Split::kTrain, tasks::kDefaultCellWorkspace);
  ASSERT_TRUE(episode.ok()) << episode.status();
  auto action = tasks::OracleActionFor(*episode, "s1", ObjectPoseMapOf((*world)->ObjectStates()));
  ASSERT_TRUE(action.ok()) << action.status();
  auto state = (*world)->GetArmState("left");
  ASSERT_TRUE(state.ok());
  testing::PickPlaceOptions options;
  options.pick_yaw_rad = action->pick_yaw_rad;
  options.place_yaw_rad = action->place_yaw_rad;
  options.return_to_start = true;
  auto plan = testing::MakePickPlace(*config, "left", state->positions_rad, action->pick_position_m,
                                     action->place_position_m + Eigen::Vector3d(0, 0, 0.002), options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  // First part: grip the left handle and lift it to the top of the pick column, holding on. The tray hangs
  // from the cup with its far end on the table, tilted beyond the 8.5 degrees at which the block slides.
  RoundCommand lift;
  lift.trajectories.push_back({plan->trajectory.arm, {}});
  for (const JointWaypoint& waypoint : plan->trajectory.waypoints) {
    lift.trajectories[0].waypoints.push_back(waypoint);
    if (waypoint.time_s > plan->suction[0].time_s + 1.0 &&
        waypoint.positions_rad == plan->trajectory.waypoints[1].positions_rad)
      break;
  }
  lift.suction_events = {plan->suction[0]};
  ASSERT_TRUE((*world)->ExecuteRound(lift).ok());
  auto tray = (*world)->GetObjectState("tray");
  ASSERT_TRUE(tray.ok());
  const double tilt =
      std::acos(std::clamp((tray->pose.orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
  std::printf("tray tilt with one handle lifted: %.1f deg\n", tilt * 180 / M_PI);
  EXPECT_GT(tilt, 8.5 * M_PI / 180.0);
  (*world)->Reset(*SimObjectsFromEpisode(*episode), 2).IgnoreError();
  RoundCommand command;
  command.trajectories.push_back(plan->trajectory);
  command.suction_events = plan->suction;
  bool held = false;
  auto result = (*world)->ExecuteRound(command, [&](const RoundProgress& p) {
    for (const ArmState& arm : p.arms) held |= arm.held_object_id == "tray";
  });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(held);
  auto evaluation = tasks::EvaluateEpisode(*episode, ObjectPoseMapOf((*world)->ObjectStates()));
  ASSERT_TRUE(evaluation.ok()) << evaluation.status();
  std::printf("one arm alone: reward %.3f (%s)\n", evaluation->reward, evaluation->details[0].reason.c_str());
  EXPECT_LE(evaluation->reward, 0.5) << evaluation->details[0].reason;
  EXPECT_THAT(evaluation->details[0].reason, ::testing::HasSubstr("out of the tray's middle"));
}

// The lid subtask depends on the roll subtask for a physical reason: a lid put on first closes the bowl, the
// roll then lands on the lid, and the set earns nothing.
TEST(TwoArmFamilyPhysicsTest, LidBeforeRollLeavesTheRollOutAndTheSetUnscored) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  auto episode = ResetWorldToTask(**world, "roll-in-bowl-then-lid", 1, tasks::Split::kTrain,
                                  tasks::kDefaultCellWorkspace);
  ASSERT_TRUE(episode.ok()) << episode.status();
  const int sets = static_cast<int>(episode->subtasks.size()) / 2;
  const std::string roll_subtask = episode->subtasks[0].id;
  const std::string lid_subtask = episode->subtasks[sets].id;
  for (const std::string& id : {lid_subtask, roll_subtask}) {
    auto action = tasks::OracleActionFor(*episode, id, ObjectPoseMapOf((*world)->ObjectStates()));
    ASSERT_TRUE(action.ok()) << action.status();
    // The roll is released where it meets the closed lid (a real arm stops on contact; the simulated one
    // would drive the roll through the lid).
    if (id == roll_subtask) action->place_position_m.z() += tasks::kBowlHeightM + tasks::kLidThicknessM;
    bool planned = false;
    for (const std::string arm : {"left", "right"}) {
      auto state = (*world)->GetArmState(arm);
      ASSERT_TRUE(state.ok());
      testing::PickPlaceOptions options;
      options.pick_yaw_rad = action->pick_yaw_rad;
      options.place_yaw_rad = action->place_yaw_rad;
      options.return_to_start = true;
      auto plan = testing::MakePickPlace(*config, arm, state->positions_rad, action->pick_position_m,
                                         action->place_position_m + Eigen::Vector3d(0, 0, 0.002), options);
      if (!plan.ok()) continue;
      RoundCommand command;
      command.trajectories.push_back(plan->trajectory);
      command.suction_events = plan->suction;
      ASSERT_TRUE((*world)->ExecuteRound(command).ok());
      planned = true;
      break;
    }
    ASSERT_TRUE(planned) << id;
  }
  auto evaluation = tasks::EvaluateEpisode(*episode, ObjectPoseMapOf((*world)->ObjectStates()));
  ASSERT_TRUE(evaluation.ok()) << evaluation.status();
  EXPECT_DOUBLE_EQ(evaluation->reward, 0.0);
  auto roll = (*world)->GetObjectState(episode->subtasks[0].pick.object_id);
  ASSERT_TRUE(roll.ok());
  EXPECT_GT(roll->pose.position_m.z(), 0.035) << "the roll should lie on the lid, above the bowl's rim";
}

// Issue 15 point 3: the same oracle with parallel grippers (deploy/cells/sim_gripper.yaml): friction grasps,
// no weld. Seeds 1..EXS2D_GRIPPER_ORACLE_SEEDS (default 3) of the train split per family, in seconds.
class GripperOracleReplayTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GripperOracleReplayTest, GroundTruthDagEarnsTheFullRewardWithParallelGrippers) {
  auto config = testing::GripperCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  ASSERT_TRUE(config->arms[0].has_parallel_gripper && config->arms[1].has_parallel_gripper);
  auto world = SimWorld::Create(*config);
  ASSERT_TRUE(world.ok()) << world.status();
  const char* value = std::getenv("EXS2D_GRIPPER_ORACLE_SEEDS");
  const int seeds = value != nullptr && std::atoi(value) > 0 ? std::atoi(value) : 3;
  int successes = 0;
  double reward_sum = 0.0;
  std::string failures;
  for (int seed = 1; seed <= seeds; ++seed) {
    auto episode =
        ResetWorldToTask(**world, GetParam(), seed, tasks::Split::kTrain, tasks::kDefaultCellWorkspace);
    ASSERT_TRUE(episode.ok()) << episode.status();
    Oracle oracle(*config, **world, *episode);
    oracle.UseParallelGripper(0.015);  // grasp_depth_m of deploy/cells/sim_gripper.yaml
    const std::string log = oracle.Run();
    auto evaluation = tasks::EvaluateEpisode(*episode, ObjectPoseMapOf((*world)->ObjectStates()));
    ASSERT_TRUE(evaluation.ok()) << evaluation.status();
    reward_sum += evaluation->reward;
    if (evaluation->reward >= tasks::kSuccessReward) {
      ++successes;
    } else {
      absl::StrAppend(&failures, "seed ", seed, ": reward ", evaluation->reward, "\n", log);
    }
  }
  std::printf(
      "gripper oracle replay %s (train): %d/%d episodes with reward >= %.2f (strict SR %.1f %%), mean "
      "reward x 100 = %.1f\n",
      GetParam().c_str(), successes, seeds, tasks::kSuccessReward, 100.0 * successes / seeds,
      100.0 * reward_sum / seeds);
  RecordProperty("successes", successes);
  EXPECT_EQ(successes, seeds) << failures;
}

INSTANTIATE_TEST_SUITE_P(Families, GripperOracleReplayTest,
                         ::testing::Values(std::string("stack-blocks-in-zone"),
                                           std::string("blocks-in-bowls")),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

INSTANTIATE_TEST_SUITE_P(Families, OracleReplayTest,
                         ::testing::Values(ReplayCase{"stack-blocks-in-zone", tasks::Split::kTrain},
                                           ReplayCase{"stack-blocks-in-zone", tasks::Split::kEval},
                                           ReplayCase{"blocks-in-bowls", tasks::Split::kTrain},
                                           ReplayCase{"blocks-in-bowls", tasks::Split::kEval},
                                           ReplayCase{"symmetric-letters", tasks::Split::kTrain},
                                           ReplayCase{"symmetric-letters", tasks::Split::kEval},
                                           ReplayCase{"assemble-kit", tasks::Split::kTrain},
                                           ReplayCase{"assemble-kit", tasks::Split::kEval},
                                           ReplayCase{"roll-in-bowl-then-lid", tasks::Split::kTrain},
                                           ReplayCase{"roll-in-bowl-then-lid", tasks::Split::kEval},
                                           ReplayCase{"carry-tray-to-stand", tasks::Split::kTrain},
                                           ReplayCase{"carry-tray-to-stand", tasks::Split::kEval},
                                           ReplayCase{"fold-cloth", tasks::Split::kTrain},
                                           ReplayCase{"fold-cloth", tasks::Split::kEval}),
                         [](const ::testing::TestParamInfo<ReplayCase>& info) {
                           std::string name =
                               absl::StrCat(info.param.family, "_", tasks::SplitName(info.param.split));
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

}  // namespace
}  // namespace exs2d::arm_gateway::sim
