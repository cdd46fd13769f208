#include "sim/tasks/episode_evaluator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/geometry/angles.h"
#include "common/status/status_macros.h"
#include "sim/tasks/stroke_geometry.h"

namespace exs2d::sim::tasks {
namespace {

double Degrees(double radians) { return radians * 180.0 / M_PI; }

// Resolves the pose of every object the goals use, with the fallbacks and checks the header documents.
class PoseLookup {
 public:
  PoseLookup(const Episode& episode, const ObjectPoseMap& final_poses)
      : episode_(episode), final_poses_(final_poses) {}

  absl::StatusOr<ObjectPose3> Get(const std::string& id) const {
    const TaskObject* object = FindObject(episode_, id);
    if (object == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("episode goal names unknown object \"", id, "\""));
    }
    auto it = final_poses_.find(id);
    if (it == final_poses_.end()) {
      if (object->movable) {
        return absl::InvalidArgumentError(
            absl::StrCat("final_poses has no pose for movable object \"", id, "\""));
      }
      return PoseFromSe2(object->pose, object->z_m);
    }
    const ObjectPose3& pose = it->second;
    if (!pose.position_m.allFinite() || !pose.orientation.coeffs().allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("final_poses[\"", id, "\"] is not finite"));
    }
    if (pose.orientation.norm() < 1e-9) {
      return absl::InvalidArgumentError(
          absl::StrCat("final_poses[\"", id, "\"].orientation is a zero quaternion"));
    }
    ObjectPose3 normalized = pose;
    normalized.orientation.normalize();
    return normalized;
  }

  absl::StatusOr<const TaskObject*> Object(const std::string& id) const {
    const TaskObject* object = FindObject(episode_, id);
    if (object == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("episode goal names unknown object \"", id, "\""));
    }
    return object;
  }

 private:
  const Episode& episode_;
  const ObjectPoseMap& final_poses_;
};

// Position of a world point in the zone frame (zone yaw only: zones lie flat).
Eigen::Vector3d InZoneFrame(const ObjectPose3& zone, const Eigen::Vector3d& world_point) {
  const double yaw = YawOf(zone.orientation);
  const Eigen::Vector3d offset = world_point - zone.position_m;
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return Eigen::Vector3d(c * offset.x() + s * offset.y(), -s * offset.x() + c * offset.y(), offset.z());
}

absl::Status EvaluateStack(const Goal& goal, const PoseLookup& lookup, std::vector<ObjectGoalResult>& details,
                           double& reward) {
  if (goal.target_ids.size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal ", goal.id, ": a stack goal needs exactly one zone"));
  }
  if (goal.level_height_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("goal ", goal.id, ": level_height_m must be positive"));
  }
  ASSIGN_OR_RETURN(const ObjectPose3 zone, lookup.Get(goal.target_ids[0]));
  const int count = static_cast<int>(goal.object_ids.size());
  std::vector<ObjectGoalResult> results(count);
  std::vector<int> level_of(count, -1);
  std::map<int, int> occupant;  // level -> index of the first block found there.
  for (int i = 0; i < count; ++i) {
    ObjectGoalResult& result = results[i];
    result.goal_id = goal.id;
    result.object_id = goal.object_ids[i];
    ASSIGN_OR_RETURN(const ObjectPose3 pose, lookup.Get(goal.object_ids[i]));
    ASSIGN_OR_RETURN(const TaskObject* object, lookup.Object(goal.object_ids[i]));
    // The block's centre decides "inside": its bottom centre and top centre share the xy when upright.
    const Eigen::Vector3d centre =
        pose.position_m + pose.orientation * Eigen::Vector3d(0, 0, 0.5 * object->height_m);
    const Eigen::Vector3d local = InZoneFrame(zone, centre);
    if (std::abs(local.x()) > goal.zone_half_x_m || std::abs(local.y()) > goal.zone_half_y_m) {
      result.reason =
          absl::StrFormat("centre at (%.3f, %.3f) m in the zone frame is outside the %.3f x %.3f m zone",
                          local.x(), local.y(), 2 * goal.zone_half_x_m, 2 * goal.zone_half_y_m);
      continue;
    }
    const double bottom = pose.position_m.z() - zone.position_m.z();
    const int level = static_cast<int>(std::lround(bottom / goal.level_height_m));
    const double error = bottom - level * goal.level_height_m;
    if (level < 0 || level >= count || std::abs(error) > goal.z_tolerance_m) {
      result.reason = absl::StrFormat(
          "inside the zone but its bottom at z = %.3f m is not at a stack level "
          "(multiples of %.3f m, tolerance %.3f m)",
          bottom, goal.level_height_m, goal.z_tolerance_m);
      continue;
    }
    auto [it, inserted] = occupant.emplace(level, i);
    if (!inserted) {
      result.reason = absl::StrCat("level ", level, " is already taken by ", goal.object_ids[it->second]);
      continue;
    }
    level_of[i] = level;
  }
  int filled = 0;
  while (occupant.count(filled) > 0) ++filled;
  const double per_object = goal.weight / std::max(1, count);
  for (int i = 0; i < count; ++i) {
    ObjectGoalResult& result = results[i];
    if (level_of[i] < 0) continue;
    result.target_id = absl::StrCat(goal.target_ids[0], "#level", level_of[i]);
    if (level_of[i] < filled) {
      result.satisfied = true;
      result.credit = per_object;
      reward += per_object;
      result.reason = absl::StrCat("at stack level ", level_of[i], " inside ", goal.target_ids[0]);
    } else {
      result.reason = absl::StrCat("at level ", level_of[i], " but level ", filled,
                                   " below it holds no block of the stack");
    }
  }
  details.insert(details.end(), results.begin(), results.end());
  return absl::OkStatus();
}

// Kuhn's augmenting paths: the goals hold at most a handful of objects.
bool Augment(int object, const std::vector<std::vector<int>>& candidates, std::vector<int>& target_owner,
             std::vector<bool>& visited) {
  for (int target : candidates[object]) {
    if (visited[target]) continue;
    visited[target] = true;
    if (target_owner[target] < 0 || Augment(target_owner[target], candidates, target_owner, visited)) {
      target_owner[target] = object;
      return true;
    }
  }
  return false;
}

absl::Status EvaluatePose(const Goal& goal, const PoseLookup& lookup, std::vector<ObjectGoalResult>& details,
                          double& reward) {
  const int count = static_cast<int>(goal.object_ids.size());
  if (static_cast<int>(goal.allowed_targets.size()) != count) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal ", goal.id, ": allowed_targets must have one entry per object"));
  }
  std::map<std::string, int> target_index;
  for (const std::string& id : goal.target_ids)
    target_index.emplace(id, static_cast<int>(target_index.size()));
  std::vector<ObjectPose3> target_poses;
  for (const std::string& id : goal.target_ids) {
    ASSIGN_OR_RETURN(ObjectPose3 pose, lookup.Get(id));
    target_poses.push_back(pose);
  }
  std::vector<std::vector<int>> candidates(count);
  std::vector<std::string> misses(count);
  for (int i = 0; i < count; ++i) {
    ASSIGN_OR_RETURN(const ObjectPose3 pose, lookup.Get(goal.object_ids[i]));
    ASSIGN_OR_RETURN(const TaskObject* object, lookup.Object(goal.object_ids[i]));
    double nearest = std::numeric_limits<double>::infinity();
    std::string nearest_reason = "it has no allowed target";
    for (const std::string& target_id : goal.allowed_targets[i]) {
      auto it = target_index.find(target_id);
      if (it == target_index.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat("goal ", goal.id, ": allowed target \"", target_id, "\" is not in target_ids"));
      }
      const ObjectPose3& target = target_poses[it->second];
      const double distance = (pose.position_m.head<2>() - target.position_m.head<2>()).norm();
      const double yaw_error = goal.yaw_tolerance_rad > 0.0
                                   ? geometry::YawDistance(YawOf(pose.orientation), YawOf(target.orientation),
                                                           object->yaw_symmetry_rad)
                                   : 0.0;
      if (distance <= goal.pos_tolerance_m && yaw_error <= goal.yaw_tolerance_rad) {
        candidates[i].push_back(it->second);
        continue;
      }
      if (distance < nearest) {
        nearest = distance;
        nearest_reason =
            distance > goal.pos_tolerance_m
                ? absl::StrFormat("nearest allowed target %s is %.3f m away (tolerance %.3f m)", target_id,
                                  distance, goal.pos_tolerance_m)
                : absl::StrFormat(
                      "at %s (%.3f m) but the yaw error %.1f deg modulo %.0f deg exceeds %.1f deg", target_id,
                      distance, Degrees(yaw_error), Degrees(object->yaw_symmetry_rad),
                      Degrees(goal.yaw_tolerance_rad));
      }
    }
    misses[i] = nearest_reason;
  }
  std::vector<int> target_owner(goal.target_ids.size(), -1);
  for (int i = 0; i < count; ++i) {
    std::vector<bool> visited(goal.target_ids.size(), false);
    Augment(i, candidates, target_owner, visited);
  }
  std::vector<int> matched(count, -1);
  for (int t = 0; t < static_cast<int>(target_owner.size()); ++t) {
    if (target_owner[t] >= 0) matched[target_owner[t]] = t;
  }
  const double per_object = goal.weight / std::max(1, count);
  for (int i = 0; i < count; ++i) {
    ObjectGoalResult result;
    result.goal_id = goal.id;
    result.object_id = goal.object_ids[i];
    if (matched[i] >= 0) {
      result.target_id = goal.target_ids[matched[i]];
      result.satisfied = true;
      result.credit = per_object;
      reward += per_object;
      result.reason = absl::StrCat("in ", result.target_id, " within tolerance");
    } else if (!candidates[i].empty()) {
      std::vector<std::string> names;
      for (int t : candidates[i]) names.push_back(goal.target_ids[t]);
      result.reason =
          absl::StrCat("fits ", absl::StrJoin(names, ", "), " but each is taken by another object");
    } else {
      result.reason = misses[i];
    }
    details.push_back(std::move(result));
  }
  return absl::OkStatus();
}

// Fraction of the object's sample points inside the zone square.
absl::StatusOr<double> FractionInside(const Goal& goal, const std::string& id, const ObjectPose3& zone,
                                      const PoseLookup& lookup) {
  ASSIGN_OR_RETURN(const ObjectPose3 pose, lookup.Get(id));
  ASSIGN_OR_RETURN(const TaskObject* object, lookup.Object(id));
  std::vector<GeometryBox> solid;
  for (const GeometryBox& box : object->boxes) {
    if (box.collides) solid.push_back(box);
  }
  const std::vector<Eigen::Vector3d> points = SampleBoxPoints(solid, kZoneSampleSpacingM);
  if (points.empty()) return 0.0;
  int inside = 0;
  for (const Eigen::Vector3d& point : points) {
    const Eigen::Vector3d world = pose.position_m + pose.orientation * point;
    const Eigen::Vector3d local = InZoneFrame(zone, world);
    if (std::abs(local.x()) <= goal.zone_half_x_m && std::abs(local.y()) <= goal.zone_half_y_m &&
        world.z() <= kZoneMaxHeightM) {
      ++inside;
    }
  }
  return static_cast<double>(inside) / static_cast<double>(points.size());
}

absl::Status EvaluateZone(const Goal& goal, const PoseLookup& lookup, std::vector<ObjectGoalResult>& details,
                          double& reward) {
  if (goal.target_ids.size() != 1) {
    return absl::InvalidArgumentError(absl::StrCat("goal ", goal.id, ": a zone goal needs exactly one zone"));
  }
  ASSIGN_OR_RETURN(const ObjectPose3 zone, lookup.Get(goal.target_ids[0]));
  const double per_object = goal.weight / std::max<size_t>(1, goal.object_ids.size());
  double goal_reward = 0.0;
  for (const std::string& id : goal.object_ids) {
    ASSIGN_OR_RETURN(const double fraction, FractionInside(goal, id, zone, lookup));
    ObjectGoalResult result;
    result.goal_id = goal.id;
    result.object_id = id;
    result.target_id = goal.target_ids[0];
    result.credit = per_object * fraction;
    result.satisfied = fraction >= 1.0 - 1e-9;
    result.reason = absl::StrFormat("%.0f%% of its points inside %s (should be in)", 100.0 * fraction,
                                    goal.target_ids[0]);
    goal_reward += result.credit;
    details.push_back(std::move(result));
  }
  for (const std::string& id : goal.excluded_object_ids) {
    ASSIGN_OR_RETURN(const double fraction, FractionInside(goal, id, zone, lookup));
    ObjectGoalResult result;
    result.goal_id = goal.id;
    result.object_id = id;
    result.credit = -per_object * fraction;
    result.satisfied = fraction <= 1e-9;
    result.reason = absl::StrFormat("%.0f%% of its points inside %s (should stay out)", 100.0 * fraction,
                                    goal.target_ids[0]);
    goal_reward += result.credit;
    details.push_back(std::move(result));
  }
  reward += std::clamp(goal_reward, 0.0, goal.weight);
  return absl::OkStatus();
}

// Angle between the object's z axis and the world's z axis.
double TiltOf(const Eigen::Quaterniond& orientation) {
  const double cos_tilt = std::clamp((orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0);
  return std::acos(cos_tilt);
}

absl::Status EvaluateCover(const Goal& goal, const PoseLookup& lookup, std::vector<ObjectGoalResult>& details,
                           double& reward) {
  const size_t count = goal.object_ids.size();
  if (goal.target_ids.size() != count || goal.cover_ids.size() != count) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal ", goal.id, ": a cover goal needs one bowl and one lid per roll"));
  }
  const double per_set = goal.weight / std::max<size_t>(1, count);
  for (size_t i = 0; i < count; ++i) {
    ASSIGN_OR_RETURN(const ObjectPose3 roll, lookup.Get(goal.object_ids[i]));
    ASSIGN_OR_RETURN(const ObjectPose3 bowl, lookup.Get(goal.target_ids[i]));
    ASSIGN_OR_RETURN(const ObjectPose3 lid, lookup.Get(goal.cover_ids[i]));
    const double roll_distance = (roll.position_m.head<2>() - bowl.position_m.head<2>()).norm();
    const double roll_bottom = roll.position_m.z() - bowl.position_m.z();
    const bool roll_in = roll_distance <= goal.pos_tolerance_m && roll_bottom < goal.rim_height_m;
    const double lid_distance = (lid.position_m.head<2>() - bowl.position_m.head<2>()).norm();
    const double lid_height_error = lid.position_m.z() - bowl.position_m.z() - goal.rim_height_m;
    const double lid_tilt = TiltOf(lid.orientation);
    const bool lid_on = lid_distance <= goal.cover_pos_tolerance_m &&
                        std::abs(lid_height_error) <= goal.z_tolerance_m &&
                        lid_tilt <= goal.tilt_tolerance_rad;
    ObjectGoalResult result;
    result.goal_id = goal.id;
    result.object_id = goal.object_ids[i];
    result.target_id = goal.target_ids[i];
    const std::string roll_text =
        roll_in ? absl::StrFormat("%s in %s (%.3f m from its centre)", goal.object_ids[i], goal.target_ids[i],
                                  roll_distance)
                : absl::StrFormat(
                      "%s not in %s (%.3f m from its centre, tolerance %.3f m; bottom %.3f m, rim "
                      "%.3f m)",
                      goal.object_ids[i], goal.target_ids[i], roll_distance, goal.pos_tolerance_m,
                      roll_bottom, goal.rim_height_m);
    const std::string lid_text =
        lid_on ? absl::StrFormat("%s on it", goal.cover_ids[i])
               : absl::StrFormat(
                     "%s not on it (%.3f m off centre, tolerance %.3f m; %.4f m off the rim, "
                     "tolerance %.4f m; tilt %.1f deg, tolerance %.1f deg)",
                     goal.cover_ids[i], lid_distance, goal.cover_pos_tolerance_m, lid_height_error,
                     goal.z_tolerance_m, Degrees(lid_tilt), Degrees(goal.tilt_tolerance_rad));
    if (roll_in && lid_on) {
      result.satisfied = true;
      result.credit = per_set;
      result.reason = absl::StrCat(roll_text, ", ", lid_text);
    } else if (roll_in) {
      result.credit = 0.5 * per_set;
      result.reason = absl::StrCat(roll_text, ", ", lid_text, ": half credit");
    } else if (lid_on) {
      result.reason = absl::StrCat(roll_text, " but ", lid_text, ": covered an empty bowl, no credit");
    } else {
      result.reason = absl::StrCat(roll_text, ", ", lid_text);
    }
    reward += result.credit;
    details.push_back(std::move(result));
  }
  return absl::OkStatus();
}

absl::Status EvaluateCarry(const Goal& goal, const PoseLookup& lookup, std::vector<ObjectGoalResult>& details,
                           double& reward) {
  if (goal.object_ids.size() != 1 || goal.target_ids.size() != 1 || goal.end_points_m.size() != 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("goal ", goal.id, ": a carry goal needs one object, one stand and two end points"));
  }
  ASSIGN_OR_RETURN(const ObjectPose3 tray, lookup.Get(goal.object_ids[0]));
  ASSIGN_OR_RETURN(const ObjectPose3 stand, lookup.Get(goal.target_ids[0]));
  std::vector<Eigen::Vector3d> ends;
  std::vector<Eigen::Vector3d> seats;
  for (const Eigen::Vector2d& point : goal.end_points_m) {
    ends.push_back(tray.position_m + tray.orientation * Eigen::Vector3d(point.x(), point.y(), 0.0));
    seats.push_back(stand.position_m +
                    stand.orientation * Eigen::Vector3d(point.x(), point.y(), goal.rim_height_m));
  }
  // Each end on a distinct seat: try both assignments (the tray may have turned by half a turn).
  auto on = [&](int end, int seat) {
    return (ends[end].head<2>() - seats[seat].head<2>()).norm() <= goal.pos_tolerance_m &&
           std::abs(ends[end].z() - seats[seat].z()) <= goal.z_tolerance_m;
  };
  const int straight = (on(0, 0) ? 1 : 0) + (on(1, 1) ? 1 : 0);
  const int crossed = (on(0, 1) ? 1 : 0) + (on(1, 0) ? 1 : 0);
  const int ends_on = std::max(straight, crossed);
  std::vector<std::string> off;
  for (int end = 0; end < 2; ++end) {
    double nearest = std::numeric_limits<double>::infinity();
    double dz = 0.0;
    for (int seat = 0; seat < 2; ++seat) {
      const double distance = (ends[end].head<2>() - seats[seat].head<2>()).norm();
      if (distance < nearest) {
        nearest = distance;
        dz = ends[end].z() - seats[seat].z();
      }
    }
    off.push_back(absl::StrFormat("end %d: %.3f m from the nearest seat (tolerance %.3f m), %.3f m above it",
                                  end, nearest, goal.pos_tolerance_m, dz));
  }
  bool payloads_on = true;
  std::vector<std::string> payload_text;
  for (const std::string& id : goal.carried_ids) {
    ASSIGN_OR_RETURN(const ObjectPose3 payload, lookup.Get(id));
    const Eigen::Vector3d local = tray.orientation.conjugate() * (payload.position_m - tray.position_m);
    const bool inside = std::abs(local.x()) <= goal.zone_half_x_m &&
                        std::abs(local.y()) <= goal.zone_half_y_m &&
                        std::abs(local.z() - goal.level_height_m) <= goal.z_tolerance_m;
    payloads_on &= inside;
    payload_text.push_back(absl::StrFormat("%s %s the tray's middle (at %.3f, %.3f, %.3f m in its frame)", id,
                                           inside ? "in" : "out of", local.x(), local.y(), local.z()));
  }
  ObjectGoalResult result;
  result.goal_id = goal.id;
  result.object_id = goal.object_ids[0];
  result.target_id = goal.target_ids[0];
  result.credit = goal.weight * 0.5 * ends_on * (payloads_on ? 1.0 : 0.5);
  result.satisfied = ends_on == 2 && payloads_on;
  result.reason = absl::StrCat(ends_on, " of 2 ends on the stand (", absl::StrJoin(off, "; "), "); ",
                               absl::StrJoin(payload_text, "; "));
  reward += result.credit;
  details.push_back(std::move(result));
  return absl::OkStatus();
}

absl::Status EvaluateFold(const Goal& goal, const PoseLookup& lookup, const ObjectPoseMap& final_poses,
                          std::vector<ObjectGoalResult>& details, double& reward) {
  if (goal.object_ids.size() != 1 || goal.fold_pairs.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "goal ", goal.id, ": a fold needs one cloth in object_ids and at least one corner pair"));
  }
  ASSIGN_OR_RETURN(const TaskObject* cloth, lookup.Object(goal.object_ids[0]));
  // Checks the cloth's own pose (present, finite) even when every corner is reported.
  ASSIGN_OR_RETURN(const ObjectPose3 cloth_pose, lookup.Get(cloth->id));
  ObjectPoseMap poses = final_poses;
  poses[cloth->id] = cloth_pose;
  const double share = goal.weight / static_cast<double>(goal.fold_pairs.size());
  for (const auto& pair : goal.fold_pairs) {
    const int corner = pair.first;
    const int onto = pair.second;
    for (int k : {corner, onto}) {
      auto it = poses.find(ClothCornerId(cloth->id, k));
      if (it != poses.end() && !it->second.position_m.allFinite()) {
        return absl::InvalidArgumentError(
            absl::StrCat("final_poses[\"", ClothCornerId(cloth->id, k), "\"] is not finite"));
      }
    }
    ASSIGN_OR_RETURN(const Eigen::Vector3d from, ClothCornerPosition(*cloth, corner, poses));
    ASSIGN_OR_RETURN(const Eigen::Vector3d to, ClothCornerPosition(*cloth, onto, poses));
    const double flat = (ClothCornerOffset(*cloth, corner) - ClothCornerOffset(*cloth, onto)).norm();
    const double distance = (from - to).norm();
    // Rounding leaves a flat cloth's corners a few 1e-17 m nearer than `flat`: that is no fold.
    const double gained = flat - distance < 1e-9 ? 0.0 : flat - distance;
    const double fraction = std::clamp(gained / std::max(flat - goal.pos_tolerance_m, 1e-9), 0.0, 1.0);
    ObjectGoalResult result;
    result.goal_id = goal.id;
    result.object_id = ClothCornerId(cloth->id, corner);
    result.target_id = ClothCornerId(cloth->id, onto);
    result.credit = share * fraction;
    result.satisfied = distance <= goal.pos_tolerance_m;
    result.reason = absl::StrFormat(
        "corner %d is %.3f m from corner %d (tolerance %.3f m, %.3f m apart on the flat cloth): %.0f%% "
        "folded",
        corner, distance, onto, goal.pos_tolerance_m, flat, 100.0 * fraction);
    reward += result.credit;
    details.push_back(std::move(result));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<EpisodeEvaluation> EvaluateEpisode(const Episode& episode, const ObjectPoseMap& final_poses) {
  const PoseLookup lookup(episode, final_poses);
  EpisodeEvaluation evaluation;
  double reward = 0.0;
  for (const Goal& goal : episode.goals) {
    switch (goal.metric) {
      case GoalMetric::kStack:
        RETURN_IF_ERROR(EvaluateStack(goal, lookup, evaluation.details, reward));
        break;
      case GoalMetric::kPose:
        RETURN_IF_ERROR(EvaluatePose(goal, lookup, evaluation.details, reward));
        break;
      case GoalMetric::kZone:
        RETURN_IF_ERROR(EvaluateZone(goal, lookup, evaluation.details, reward));
        break;
      case GoalMetric::kCover:
        RETURN_IF_ERROR(EvaluateCover(goal, lookup, evaluation.details, reward));
        break;
      case GoalMetric::kCarry:
        RETURN_IF_ERROR(EvaluateCarry(goal, lookup, evaluation.details, reward));
        break;
      case GoalMetric::kFold:
        RETURN_IF_ERROR(EvaluateFold(goal, lookup, final_poses, evaluation.details, reward));
        break;
    }
  }
  evaluation.reward = std::clamp(reward, 0.0, 1.0);
  evaluation.success = evaluation.reward >= kSuccessReward;
  return evaluation;
}

}  // namespace exs2d::sim::tasks
