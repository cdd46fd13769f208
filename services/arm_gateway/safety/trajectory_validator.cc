#include "services/arm_gateway/safety/trajectory_validator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/cell/safety_envelope.h"
#include "common/cell/scene_obstacles.h"
#include "common/status/status_macros.h"

namespace exs2d::arm_gateway {
namespace {

// What one arm carries in a round: `object` from its first grip-on at `from_s` until the next grip-off at
// `until_s` (infinity when it keeps it), fixed to the tool as it was grasped; and the neighbours it touches
// from the side at rest (robot::SideTouchingBoxes) at the grasp and at the release. The carrying arm may
// touch those while the object leaves its rest and while it reaches it, the coordinator's rule for the pick
// ascent and the place descent; here bounded in time by the first (last) collision-free sample after (before)
// the grip, and in space by kRestDriftM: an object pushed sideways into its neighbour is still refused.
struct Carried {
  double from_s = 0.0;
  double until_s = std::numeric_limits<double>::infinity();
  robot::HeldObject object;
  std::set<std::string> beside_at_grasp, beside_at_release;
  Eigen::Vector3d centre_at_grasp = Eigen::Vector3d::Zero(), centre_at_release = Eigen::Vector3d::Zero();
};
constexpr double kRestDriftM = 0.01;

// The carried box in the tool frame: the scene box where perception saw it, relative to the tool at the
// grasp (robot::GraspedAsSeen), when the tool is on it then (over its footprint, within kOnObjectM of its top
// height: anywhere on its top, e.g. a tray's handle at one end); otherwise (the second leg of a relay picks
// it elsewhere) the box hanging below the tool tip. Its bottom is raised by
// the support clearance (robot::RaisedBottom, the coordinator's rule), so the contact of a box with what it
// stands on at the grasp and the release is not a collision.
constexpr double kOnObjectM = 0.03;

robot::HeldObject Grasped(const Eigen::Isometry3d& tool_in_world, const robot::BoxObstacle& box,
                          double support_clearance_m) {
  const Eigen::Vector3d top = box.pose_in_world * Eigen::Vector3d(0.0, 0.0, 0.5 * box.size_m.z());
  const bool on_it = robot::CoversXy(box, tool_in_world.translation()) &&
                     std::abs(tool_in_world.translation().z() - top.z()) <= kOnObjectM;
  const robot::HeldObject held = on_it ? robot::GraspedAsSeen(tool_in_world, box)
                                       : robot::HeldObject::BelowTool(box.size_m, 0.0, box.name);
  return robot::RaisedBottom(held, support_clearance_m);
}

// The other body of `contact` when one of its bodies is `arm`'s ("<arm>/..."), else null.
const std::string* OtherThanArm(const robot::CollisionContact& contact, const std::string& arm) {
  const std::string prefix = absl::StrCat(arm, "/");
  if (absl::StartsWith(contact.body_a, prefix)) return &contact.body_b;
  if (absl::StartsWith(contact.body_b, prefix)) return &contact.body_a;
  return nullptr;
}

}  // namespace

absl::StatusOr<std::unique_ptr<TrajectoryValidator>> TrajectoryValidator::Create(
    std::shared_ptr<const cell::CellModel> cell, const SafetyOptions& options) {
  if (cell == nullptr) return absl::InvalidArgumentError("safety: no cell model");
  if (!(options.check_resolution_rad > 0) || !(options.start_tolerance_rad > 0) || options.speed_tolerance < 0) {
    return absl::InvalidArgumentError("safety: resolutions and tolerances must be positive");
  }
  if (!(options.support_clearance_m >= 0.0 && options.support_clearance_m <= 0.05)) {
    return absl::InvalidArgumentError("safety.support_clearance_m: must be in [0, 0.05]");
  }
  ASSIGN_OR_RETURN(std::unique_ptr<robot::CellCollisionChecker> checker, cell->MakeCollisionChecker());
  return std::unique_ptr<TrajectoryValidator>(new TrajectoryValidator(std::move(cell), options, std::move(checker)));
}

absl::Status TrajectoryValidator::Validate(const RoundCommand& command, const std::vector<ArmStatus>& current) const {
  const auto& arms = cell_->arms();
  std::map<std::string, int> arm_index;
  for (int i = 0; i < static_cast<int>(arms.size()); ++i) arm_index[arms[i].name] = i;
  std::map<std::string, const ArmStatus*> status_of;
  for (const ArmStatus& status : current) status_of[status.name] = &status;

  std::vector<const ArmMotion*> motion_of(arms.size(), nullptr);
  for (size_t m = 0; m < command.arms.size(); ++m) {
    const ArmMotion& motion = command.arms[m];
    const std::string field = absl::StrCat("trajectory.arms[", m, "]");
    auto index = arm_index.find(motion.arm);
    if (index == arm_index.end()) {
      return absl::NotFoundError(absl::StrCat(field, ".arm: unknown arm \"", motion.arm, "\""));
    }
    if (motion_of[index->second] != nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".arm: arm \"", motion.arm, "\" listed twice"));
    }
    motion_of[index->second] = &motion;
    const cell::CellArm& arm = arms[index->second];
    const robot::RobotModel& robot = *arm.robot;
    if (motion.waypoints.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".points: empty"));
    }
    for (size_t k = 0; k < motion.waypoints.size(); ++k) {
      const TrajectoryWaypoint& p = motion.waypoints[k];
      if (!std::isfinite(p.time_s) || p.time_s < 0 || (k > 0 && !(p.time_s > motion.waypoints[k - 1].time_s))) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".points[", k, "].time_from_start_s: times must be finite, >= 0, increasing"));
      }
      if (p.positions_rad.size() != robot.dof()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".points[", k, "].positions_rad: expected ",
                                                       robot.dof(), " joints, got ", p.positions_rad.size()));
      }
      if (!p.positions_rad.allFinite()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".points[", k, "].positions_rad: non-finite"));
      }
      if (absl::Status limits = robot.ValidateJointPositions(p.positions_rad, 1e-6); !limits.ok()) {
        return absl::FailedPreconditionError(absl::StrCat("safety: arm ", motion.arm, " waypoint ", k,
                                                          " violates joint limits: ", limits.message()));
      }
      if (k > 0) {
        const TrajectoryWaypoint& prev = motion.waypoints[k - 1];
        const double dt = p.time_s - prev.time_s;
        const Eigen::VectorXd limit = robot.max_velocities() * (1.0 + options_.speed_tolerance);
        for (int j = 0; j < robot.dof(); ++j) {
          const double speed = std::abs(p.positions_rad[j] - prev.positions_rad[j]) / dt;
          if (speed > limit[j]) {
            return absl::FailedPreconditionError(absl::StrFormat(
                "safety: arm %s waypoint %d: joint %s at %.3f rad/s exceeds its limit %.3f rad/s", motion.arm, k,
                robot.joints()[j].name, speed, robot.max_velocities()[j]));
          }
        }
      }
      const Eigen::Vector3d tip = arm.ToolPoseInWorld(p.positions_rad).translation();
      if (!cell::ToolTipInsideEnvelope(cell_->config(), tip)) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "safety: arm %s waypoint %d: tool tip (%.3f, %.3f, %.3f) m leaves the safety envelope: %s", motion.arm, k,
            tip.x(), tip.y(), tip.z(), cell::DescribeEnvelopeViolation(cell_->config(), tip)));
      }
    }
    for (size_t g = 0; g < motion.gripper_actions.size(); ++g) {
      const double t = motion.gripper_actions[g].time_s;
      if (!std::isfinite(t) || t < 0 || (g > 0 && t < motion.gripper_actions[g - 1].time_s)) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".gripper_events[", g, "].time_from_start_s: finite, >= 0 and in order"));
      }
    }
    auto status = status_of.find(motion.arm);
    if (status == status_of.end()) {
      return absl::FailedPreconditionError(absl::StrCat("safety: no state for arm ", motion.arm));
    }
    const Eigen::VectorXd& now = status->second->joint_positions_rad;
    if (now.size() != robot.dof() ||
        (motion.waypoints.front().positions_rad - now).cwiseAbs().maxCoeff() > options_.start_tolerance_rad) {
      return absl::FailedPreconditionError(absl::StrCat("safety: arm ", motion.arm,
                                                        " waypoint 0 does not start at the arm's current joints"));
    }
  }

  // The scene (when the command carries it): every object but flat markings is an obstacle, except the ones
  // this round picks or places onto, which arms and carried objects may touch. A carried object is checked
  // from its grasp to its release against the other arm, the table, the static and the scene obstacles.
  std::vector<robot::BoxObstacle> scene_boxes;
  std::vector<std::optional<Carried>> carried(arms.size());
  // Objects held by two arms at once: the arms' bits and the boxes riding on the object.
  struct JointCarry {
    unsigned arms = 0;
    std::set<std::string> riders;
  };
  std::vector<JointCarry> joint_carries;
  if (!command.scene_objects.empty()) {
    domain::SceneDescription scene;
    scene.objects = command.scene_objects;
    // A carried object is its one enclosing box (a container's floor and walls together), as the coordinator
    // attaches it.
    const std::vector<robot::BoxObstacle> all_boxes = cell::ObstaclesFromScene(scene);
    std::map<std::string, robot::BoxObstacle> box_of;
    for (const robot::BoxObstacle& box : all_boxes) {
      if (box_of.count(box.name) == 0) box_of.emplace(box.name, *cell::EnclosingBox(all_boxes, box.name));
    }
    std::set<std::string> ids, touched;
    for (const domain::SceneObject& object : command.scene_objects) ids.insert(object.id);
    for (size_t m = 0; m < command.arms.size(); ++m) {
      const ArmMotion& motion = command.arms[m];
      const std::string field = absl::StrCat("trajectory.arms[", m, "]");
      auto grip = std::find_if(motion.gripper_actions.begin(), motion.gripper_actions.end(),
                               [](const GripperAction& g) { return g.suction_on; });
      if (grip != motion.gripper_actions.end() && motion.pick_object_id.empty()) {
        return absl::InvalidArgumentError(absl::StrCat(field,
                                                       ".pick_object_id: required when scene_objects are "
                                                       "given and the arm grips (what does it carry?)"));
      }
      const auto touch = [&](absl::string_view name, const std::string& id) -> absl::Status {
        if (id.empty()) return absl::OkStatus();
        if (ids.count(id) == 0) {
          return absl::InvalidArgumentError(
              absl::StrCat(field, ".", name, ": \"", id, "\" is not one of scene_objects"));
        }
        touched.insert(id);
        return absl::OkStatus();
      };
      RETURN_IF_ERROR(touch("pick_object_id", motion.pick_object_id));
      RETURN_IF_ERROR(touch("place_object_id", motion.place_object_id));
      if (grip == motion.gripper_actions.end()) continue;
      auto box = box_of.find(motion.pick_object_id);
      if (box == box_of.end()) continue;  // a flat marking: nothing to carry
      Carried c;
      c.from_s = grip->time_s;
      auto release = std::find_if(grip, motion.gripper_actions.end(),
                                  [](const GripperAction& g) { return !g.suction_on; });
      if (release != motion.gripper_actions.end()) c.until_s = release->time_s;
      c.object = Grasped(arms[arm_index.at(motion.arm)].ToolPoseInWorld(motion.PositionAt(c.from_s)),
                         box->second, options_.support_clearance_m);
      carried[arm_index.at(motion.arm)] = std::move(c);
    }
    // One object carried by both arms at once (a simultaneity group lifting a tray by its two handles) is one
    // body: both copies are checked, the checker leaves out the pairs between them and each copy against the
    // other holder's tool (same held name); what rides on it (cell::RidingOn, a block on the tray) is no
    // obstacle while both hold it, as in the coordinator.
    for (size_t a = 0; a < arms.size(); ++a) {
      for (size_t b = a + 1; b < arms.size(); ++b) {
        if (carried[a] && carried[b] && carried[a]->object.name == carried[b]->object.name &&
            carried[a]->from_s < carried[b]->until_s && carried[b]->from_s < carried[a]->until_s) {
          joint_carries.push_back(
              {(1u << a) | (1u << b), cell::RidingOn(all_boxes, carried[a]->object.name)});
        }
      }
    }
    scene_boxes = cell::ObstaclesFromScene(scene, std::vector<std::string>(touched.begin(), touched.end()));
  }
  // One checker per combination of carried objects (bit a: arm a carries), built on first use.
  std::map<unsigned, std::unique_ptr<robot::CellCollisionChecker>> checkers;
  const auto checker_with = [&](unsigned key) -> absl::StatusOr<const robot::CellCollisionChecker*> {
    if (command.scene_objects.empty()) return checker_.get();
    auto it = checkers.find(key);
    if (it == checkers.end()) {
      std::map<std::string, robot::HeldObject> held;
      for (size_t a = 0; a < arms.size(); ++a) {
        if ((key & (1u << a)) != 0) held[arms[a].name] = carried[a]->object;
      }
      std::set<std::string> riding;
      for (const JointCarry& joint : joint_carries) {
        if ((key & joint.arms) == joint.arms) riding.insert(joint.riders.begin(), joint.riders.end());
      }
      std::vector<robot::BoxObstacle> boxes;
      for (const robot::BoxObstacle& box : scene_boxes) {
        if (riding.count(box.name) == 0) boxes.push_back(box);
      }
      ASSIGN_OR_RETURN(std::unique_ptr<robot::CellCollisionChecker> made,
                       cell_->MakeCollisionChecker(boxes, held));
      it = checkers.emplace(key, std::move(made)).first;
    }
    return it->second.get();
  };
  // Which arms carry at shared-clock time t (from the grip-on, up to but not including the grip-off).
  const auto carrying_at = [&](double t) {
    unsigned key = 0;
    for (size_t a = 0; a < arms.size(); ++a) {
      if (carried[a] && t >= carried[a]->from_s && t < carried[a]->until_s) key |= 1u << a;
    }
    return key;
  };
  // Every arm's joints at time t, concatenated in cell order (an arm without a motion holds its current
  // joints).
  const auto state_at = [&](double t) -> absl::StatusOr<Eigen::VectorXd> {
    Eigen::VectorXd state(checker_->total_dof());
    int offset = 0;
    for (size_t a = 0; a < arms.size(); ++a) {
      const int dof = arms[a].robot->dof();
      if (motion_of[a] != nullptr) {
        state.segment(offset, dof) = motion_of[a]->PositionAt(t);
      } else {
        auto status = status_of.find(arms[a].name);
        if (status == status_of.end() || status->second->joint_positions_rad.size() != dof) {
          return absl::FailedPreconditionError(absl::StrCat("safety: no state for arm ", arms[a].name));
        }
        state.segment(offset, dof) = status->second->joint_positions_rad;
      }
      offset += dof;
    }
    return state;
  };

  // Where arm a's carried object's centre is at time t (world frame).
  const auto centre_at = [&](size_t a, double t) -> Eigen::Vector3d {
    return (arms[a].ToolPoseInWorld(motion_of[a]->PositionAt(t)) * carried[a]->object.box_in_tool)
        .translation();
  };

  // What objects touch at rest, with the scene: each carried object's side neighbours at its grasp and its
  // release, and the boxes an arm without a motion already touches (a faulted arm holds where it stopped,
  // and what it dropped may rest against it; it does not move, so that contact is not this round's).
  std::vector<std::set<std::string>> beside_still(arms.size());
  if (!command.scene_objects.empty()) {
    for (size_t a = 0; a < arms.size(); ++a) {
      if (!carried[a]) continue;
      Carried& c = *carried[a];
      const std::string body = robot::HeldBodyName(arms[a].name, c.object.name);
      const auto beside = [&](double t) -> absl::StatusOr<std::set<std::string>> {
        ASSIGN_OR_RETURN(Eigen::VectorXd state, state_at(t));
        ASSIGN_OR_RETURN(const robot::CellCollisionChecker* checker,
                         checker_with(carrying_at(t) | (1u << a)));
        ASSIGN_OR_RETURN(robot::CollisionReport report, checker->Check(state, /*find_all=*/true));
        return robot::SideTouchingBoxes(report, body, centre_at(a, t), scene_boxes);
      };
      c.centre_at_grasp = centre_at(a, c.from_s);
      ASSIGN_OR_RETURN(c.beside_at_grasp, beside(c.from_s));
      if (std::isfinite(c.until_s)) {
        c.centre_at_release = centre_at(a, c.until_s);
        ASSIGN_OR_RETURN(c.beside_at_release, beside(c.until_s));
      }
    }
    ASSIGN_OR_RETURN(Eigen::VectorXd start, state_at(0.0));
    ASSIGN_OR_RETURN(const robot::CellCollisionChecker* checker, checker_with(carrying_at(0.0)));
    ASSIGN_OR_RETURN(robot::CollisionReport report, checker->Check(start, /*find_all=*/true));
    std::set<std::string> scene_names;
    for (const robot::BoxObstacle& box : scene_boxes) scene_names.insert(box.name);
    for (size_t a = 0; a < arms.size(); ++a) {
      if (motion_of[a] != nullptr) continue;
      for (const robot::CollisionContact& contact : report.contacts) {
        const std::string* other = OtherThanArm(contact, arms[a].name);
        if (other != nullptr && scene_names.count(*other) > 0) beside_still[a].insert(*other);
      }
    }
  }

  // Dense collision check on the shared clock. Sample times: every waypoint time of every arm, every grip
  // event, plus enough intermediate times that no joint moves more than the resolution between two samples.
  std::vector<double> times = {0.0};
  for (const ArmMotion* motion : motion_of) {
    if (motion == nullptr) continue;
    for (size_t k = 1; k < motion->waypoints.size(); ++k) {
      const TrajectoryWaypoint& a = motion->waypoints[k - 1];
      const TrajectoryWaypoint& b = motion->waypoints[k];
      const double step = (b.positions_rad - a.positions_rad).cwiseAbs().maxCoeff();
      const int n = std::max(1, static_cast<int>(std::ceil(step / options_.check_resolution_rad)));
      for (int i = 0; i <= n; ++i) times.push_back(a.time_s + (b.time_s - a.time_s) * i / n);
    }
  }
  for (const std::optional<Carried>& c : carried) {
    if (!c) continue;
    times.push_back(c->from_s);
    if (std::isfinite(c->until_s)) times.push_back(c->until_s);
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  std::vector<double> free_times, blocked_times;
  for (double t : times) {
    ASSIGN_OR_RETURN(Eigen::VectorXd state, state_at(t));
    ASSIGN_OR_RETURN(const robot::CellCollisionChecker* checker, checker_with(carrying_at(t)));
    (checker->IsCollisionFree(state.data()) ? free_times : blocked_times).push_back(t);
  }
  if (blocked_times.empty()) return absl::OkStatus();

  // A blocked sample passes only when each of its contacts is one the rest rules above allow: a carrying arm
  // (or its object) against a neighbour of the object's rest, from the grip-on to the first free sample after
  // it, or from the last free sample before the grip-off to the grip-off, with the object within kRestDriftM
  // of its rest; or an arm without a motion against what it touched at the start.
  const auto contact_allowed = [&](const robot::CollisionContact& contact, double t) {
    for (size_t a = 0; a < arms.size(); ++a) {
      const std::string* other = OtherThanArm(contact, arms[a].name);
      if (other == nullptr) continue;
      if (beside_still[a].count(*other) > 0) return true;
      if (!carried[a]) continue;
      const Carried& c = *carried[a];
      auto after = std::upper_bound(free_times.begin(), free_times.end(), c.from_s);
      const double leaves_rest_s = after == free_times.end() ? c.until_s : std::min(*after, c.until_s);
      const auto near = [&](const Eigen::Vector3d& rest) {
        return (centre_at(a, t) - rest).head<2>().norm() <= kRestDriftM;
      };
      if (t >= c.from_s && t < leaves_rest_s && c.beside_at_grasp.count(*other) > 0 &&
          near(c.centre_at_grasp)) {
        return true;
      }
      if (!std::isfinite(c.until_s)) continue;
      auto before = std::lower_bound(free_times.begin(), free_times.end(), c.until_s);
      const double reaches_rest_s =
          before == free_times.begin() ? c.from_s : std::max(*(before - 1), c.from_s);
      if (t > reaches_rest_s && t <= c.until_s && c.beside_at_release.count(*other) > 0 &&
          near(c.centre_at_release)) {
        return true;
      }
    }
    return false;
  };
  for (double t : blocked_times) {
    ASSIGN_OR_RETURN(Eigen::VectorXd state, state_at(t));
    ASSIGN_OR_RETURN(const robot::CellCollisionChecker* checker, checker_with(carrying_at(t)));
    ASSIGN_OR_RETURN(robot::CollisionReport report, checker->Check(state, /*find_all=*/true));
    std::vector<std::string> pairs;
    for (const robot::CollisionContact& c : report.contacts) {
      if (!contact_allowed(c, t)) pairs.push_back(absl::StrCat(c.body_a, " x ", c.body_b));
    }
    if (pairs.empty()) continue;
    return absl::FailedPreconditionError(absl::StrFormat(
        "safety: collision at t = %.3f s of the round (%s); nothing moved", t, absl::StrJoin(pairs, ", ")));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::arm_gateway
