#include "tools/demos/oracle_demonstrator.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/arm_gateway/backends/sim/sim_task_episode.h"
#include "sim/tasks/episode_evaluator.h"

namespace exs2d::demos {
namespace {

namespace sim_backend = ::exs2d::arm_gateway::sim;
namespace tasks = ::exs2d::sim::tasks;

// Released 2 mm above the resting height, as a contact-triggered release would (as the oracle replay test).
const Eigen::Vector3d kReleaseLift{0.0, 0.0, 0.002};

}  // namespace

absl::StatusOr<SubtaskOutcome> OracleDemonstrator::RunSubtask(const std::string& subtask_id) {
  SubtaskOutcome outcome;
  absl::StatusOr<tasks::OracleAction> action =
      tasks::OracleActionFor(episode_, subtask_id, sim_backend::ObjectPoseMapOf(world_.ObjectStates()));
  if (!action.ok()) return action.status();
  outcome.action = *action;
  std::string failures;
  for (const std::string& arm : ArmsByReach(*action)) {
    absl::StatusOr<PickPlacePlan> plan = Plan(arm, action->pick_position_m, action->pick_yaw_rad,
                                              action->place_position_m + kReleaseLift, action->place_yaw_rad);
    if (plan.ok()) {
      outcome.arm = arm;
      outcome.problems = Execute(subtask_id, *action, arm, *plan);
      return outcome;
    }
    absl::StrAppend(&failures, " ", arm, ": ", plan.status().message(), ";");
  }
  Relay(subtask_id, failures, outcome);
  return outcome;
}

void OracleDemonstrator::Relay(const std::string& subtask_id, const std::string& failures,
                               SubtaskOutcome& outcome) {
  const tasks::OracleAction& action = outcome.action;
  absl::StatusOr<sim_backend::ObjectState> object = world_.GetObjectState(action.object_id);
  if (!object.ok()) {
    outcome.problems = absl::StrCat(subtask_id, ": ", object.status().message(), "\n");
    return;
  }
  const double grasp_height = action.pick_position_m.z() - object->pose.position_m.z();
  const std::vector<Eigen::Vector2d> candidates = RelayCandidates(action.object_id);
  for (const Eigen::Vector2d& relay : candidates) {
    // The object moves by (relay - its frame) and keeps its yaw; the cup keeps its grasp on it.
    const Eigen::Vector2d shift = relay - object->pose.position_m.head<2>();
    const Eigen::Vector3d relay_tip(action.pick_position_m.x() + shift.x(),
                                    action.pick_position_m.y() + shift.y(), grasp_height);
    for (const std::string& giver : ArmsByReach(action)) {
      const std::string taker = giver == config_.arms[0].name ? config_.arms[1].name : config_.arms[0].name;
      absl::StatusOr<PickPlacePlan> leg1 = Plan(giver, action.pick_position_m, action.pick_yaw_rad,
                                                relay_tip + kReleaseLift, action.pick_yaw_rad);
      if (!leg1.ok()) continue;
      absl::StatusOr<PickPlacePlan> leg2 = Plan(taker, relay_tip, action.pick_yaw_rad,
                                                action.place_position_m + kReleaseLift, action.place_yaw_rad);
      if (!leg2.ok()) continue;
      outcome.relayed = true;
      outcome.arm = taker;
      std::string log = Execute(subtask_id + " (relay leg)", action, giver, *leg1, /*check_place=*/false);
      // Final leg, closed loop: pick the object where the relay leg actually left it.
      absl::StatusOr<tasks::OracleAction> final_action =
          tasks::OracleActionFor(episode_, subtask_id, sim_backend::ObjectPoseMapOf(world_.ObjectStates()));
      if (!final_action.ok()) {
        outcome.problems = log + subtask_id + ": " + std::string(final_action.status().message()) + "\n";
        return;
      }
      absl::StatusOr<PickPlacePlan> plan =
          Plan(taker, final_action->pick_position_m, final_action->pick_yaw_rad,
               final_action->place_position_m + kReleaseLift, final_action->place_yaw_rad);
      if (!plan.ok()) {
        outcome.problems = log + subtask_id + ": final leg: " + std::string(plan.status().message()) + "\n";
        return;
      }
      outcome.problems = log + Execute(subtask_id + " (final leg)", *final_action, taker, *plan);
      return;
    }
  }
  outcome.problems = absl::StrCat(subtask_id, ": FAILED no arm, and none of ", candidates.size(),
                                  " free relay points works:", failures, "\n");
}

absl::StatusOr<OracleDemonstrator::PickPlacePlan> OracleDemonstrator::Plan(const std::string& arm,
                                                                           const Eigen::Vector3d& pick,
                                                                           double pick_yaw,
                                                                           const Eigen::Vector3d& place,
                                                                           double place_yaw) {
  absl::StatusOr<sim_backend::ArmState> state = world_.GetArmState(arm);
  if (!state.ok()) return state.status();
  sim_backend::testing::PickPlaceOptions options;
  options.pick_yaw_rad = pick_yaw;
  options.place_yaw_rad = place_yaw;
  options.return_to_start = true;  // back to the parked start: the next capture sees no arm
  return sim_backend::testing::MakePickPlace(config_, arm, state->positions_rad, pick, place, options);
}

// Arms ordered by their horizontal reach to the place point: placing among already placed objects is where an
// outstretched wrist sweeps through its neighbours (kit holes 7 cm apart), so the arm nearer the place goes
// first.
std::vector<std::string> OracleDemonstrator::ArmsByReach(const tasks::OracleAction& action) const {
  std::vector<std::pair<double, std::string>> arms;
  for (const sim_backend::SimArmSpec& spec : config_.arms) {
    const Eigen::Vector3d& base = spec.base_pose.position_m;
    arms.push_back({(action.place_position_m - base).head<2>().norm(), spec.name});
  }
  std::sort(arms.begin(), arms.end());
  std::vector<std::string> names;
  for (const auto& arm : arms) names.push_back(arm.second);
  return names;
}

// Footprint radius of an object (object frame origin to its farthest box corner, xy).
double OracleDemonstrator::Radius(const std::string& id) const {
  const tasks::TaskObject* object = tasks::FindObject(episode_, id);
  double radius = 0.0;
  if (object == nullptr) return radius;
  for (const tasks::GeometryBox& box : object->boxes) {
    radius = std::max(radius, box.center_m.head<2>().norm() + box.half_extents_m.head<2>().norm());
  }
  return radius;
}

// Free points of the two-arm band around y = 0, nearest the band's centre first: the moved object's footprint
// keeps 1 cm from every other object's footprint (fixtures included). Points that either arm cannot reach
// fail at planning.
std::vector<Eigen::Vector2d> OracleDemonstrator::RelayCandidates(const std::string& moved_id) const {
  const double moved_radius = Radius(moved_id);
  std::vector<Eigen::Vector2d> free;
  const tasks::Workspace& w = episode_.workspace;
  const std::vector<sim_backend::ObjectState> states = world_.ObjectStates();
  for (double y = -0.22; y <= 0.2201; y += 0.02) {
    for (double x = w.x_min_m + moved_radius; x <= w.x_max_m - moved_radius + 1e-9; x += 0.02) {
      bool clear = true;
      for (const sim_backend::ObjectState& other : states) {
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
std::string OracleDemonstrator::Execute(const std::string& label, const tasks::OracleAction& action,
                                        const std::string& arm, const PickPlacePlan& plan, bool check_place) {
  sim_backend::RoundCommand command;
  command.trajectories.push_back(plan.trajectory);
  command.suction_events = plan.suction;
  const std::vector<sim_backend::ObjectState> before = world_.ObjectStates();
  bool gripped = false;
  std::string wrong_grip;
  absl::StatusOr<sim_backend::RoundResult> result =
      world_.ExecuteRound(command, [&](const sim_backend::RoundProgress& p) {
        for (const sim_backend::ArmState& state : p.arms) {
          if (state.name != arm || state.held_object_id.empty()) continue;
          if (state.held_object_id == action.object_id) {
            gripped = true;
          } else {
            wrong_grip = state.held_object_id;
          }
        }
      });
  if (!result.ok()) return absl::StrCat(label, ": round failed: ", result.status().message(), "\n");
  std::string problems;
  if (!gripped) absl::StrAppend(&problems, " never gripped ", action.object_id, ";");
  if (!wrong_grip.empty()) absl::StrAppend(&problems, " gripped ", wrong_grip, ";");
  if (!result->settled) absl::StrAppend(&problems, " did not settle;");
  absl::StatusOr<sim_backend::ObjectState> placed = world_.GetObjectState(action.object_id);
  if (check_place && placed.ok()) {
    const Eigen::Vector3d& p = placed->pose.position_m;
    const double dx = p.x() - action.object_place_pose.x_m;
    const double dy = p.y() - action.object_place_pose.y_m;
    const double dz = p.z() - action.object_place_z_m;
    const double dyaw =
        std::remainder(tasks::YawOf(placed->pose.orientation) - action.object_place_pose.yaw_rad, 2.0 * M_PI);
    if (std::hypot(dx, dy) > 0.005 || std::abs(dz) > 0.003 || std::abs(dyaw) > 0.05) {
      absl::StrAppend(
          &problems, absl::StrFormat(" placed off by (%.4f, %.4f, %.4f) m, yaw %.3f rad;", dx, dy, dz, dyaw));
    }
  }
  const std::vector<sim_backend::ObjectState> after = world_.ObjectStates();
  for (size_t k = 0; k < after.size() && k < before.size(); ++k) {
    if (after[k].id == action.object_id || !after[k].movable) continue;
    const double moved = (after[k].pose.position_m - before[k].pose.position_m).norm();
    if (moved > 0.02)
      absl::StrAppend(&problems, absl::StrFormat(" knocked %s by %.3f m;", after[k].id, moved));
  }
  return problems.empty() ? "" : absl::StrCat(label, " [", arm, "]:", problems, "\n");
}

}  // namespace exs2d::demos
