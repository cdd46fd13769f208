#include "services/grounding/test/sim_grounding_scorer.h"

#include <cmath>

#include <Eigen/Geometry>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "sim/tasks/episode_evaluator.h"

namespace exs2d::grounding::testing {
namespace {

namespace tasks = ::exs2d::sim::tasks;

const tasks::Goal* GoalOf(const tasks::Episode& episode, const std::string& id) {
  for (const tasks::Goal& g : episode.goals) {
    for (const std::string& o : g.object_ids) {
      if (o == id) return &g;
    }
  }
  return nullptr;
}

}  // namespace

bool PointOnFootprint(const tasks::TaskObject& object, const tasks::ObjectPose3& pose, const Eigen::Vector2d& p,
                      double margin_m) {
  const double yaw = tasks::YawOf(pose.orientation);
  const Eigen::Rotation2Dd r(yaw);
  const Eigen::Vector2d origin = pose.position_m.head<2>();
  for (const tasks::GeometryBox& b : object.boxes) {
    if (!b.collides) continue;
    const Eigen::Vector2d local = Eigen::Rotation2Dd(-(yaw + b.yaw_rad)) * (p - origin - r * b.center_m.head<2>());
    if (std::abs(local.x()) <= b.half_extents_m.x() + margin_m &&
        std::abs(local.y()) <= b.half_extents_m.y() + margin_m) {
      return true;
    }
  }
  return false;
}

SubtaskScore ScoreGrounding(const tasks::Episode& episode, const tasks::ObjectPoseMap& poses,
                            const tasks::PlaceTarget& truth, const GroundingResult& result) {
  SubtaskScore score;
  const tasks::TaskObject* object = tasks::FindObject(episode, truth.object_id);
  auto before_it = poses.find(truth.object_id);
  if (object == nullptr || before_it == poses.end()) {
    score.reason = absl::StrCat("the episode has no object ", truth.object_id);
    return score;
  }
  const tasks::ObjectPose3& before = before_it->second;
  const Eigen::Vector2d suction = result.pick.position_m.head<2>();
  score.pick_ok = PointOnFootprint(*object, before, suction, 0.0);
  if (!score.pick_ok) {
    std::string on = "nothing";
    for (const tasks::TaskObject& o : episode.objects) {
      auto it = poses.find(o.id);
      if (o.movable && it != poses.end() && PointOnFootprint(o, it->second, suction, 0.0)) on = o.id;
    }
    score.reason = absl::StrFormat("pick (%.3f, %.3f) is not on %s (it is on %s; grounder chose %s)", suction.x(),
                                   suction.y(), truth.object_id, on, result.pick_object_id);
  }
  const double delta = result.place.yaw_rad - result.pick.yaw_rad;
  const Eigen::Vector2d origin = before.position_m.head<2>();
  const Eigen::Vector2d moved = result.place.position_m.head<2>() + Eigen::Rotation2Dd(delta) * (origin - suction);
  score.moved_pose = {moved.x(), moved.y(), std::remainder(tasks::YawOf(before.orientation) + delta, 2 * M_PI)};
  score.moved_z_m = result.place.position_m.z() - result.object_height_m;
  if (!score.pick_ok) return score;

  const tasks::Goal* goal = GoalOf(episode, truth.object_id);
  if (goal == nullptr) {
    score.reason = absl::StrCat("no goal names ", truth.object_id);
    return score;
  }
  tasks::ObjectPoseMap after = poses;
  after[truth.object_id] = tasks::PoseFromSe2(score.moved_pose, score.moved_z_m);
  auto evaluation = tasks::EvaluateEpisode(episode, after);
  if (!evaluation.ok()) {
    score.reason = absl::StrCat("evaluator: ", evaluation.status().ToString());
    return score;
  }
  for (const tasks::ObjectGoalResult& d : evaluation->details) {
    if (d.object_id != truth.object_id || d.goal_id != goal->id) continue;
    score.place_ok = d.satisfied;
    if (!d.satisfied) {
      score.reason = absl::StrFormat("place: %s; moved to (%.3f, %.3f, z %.3f, yaw %.1f deg), truth (%.3f, %.3f, "
                                     "z %.3f, yaw %.1f deg) in %s; grounder chose %s",
                                     d.reason, moved.x(), moved.y(), score.moved_z_m,
                                     score.moved_pose.yaw_rad * 180 / M_PI, truth.pose.x_m, truth.pose.y_m, truth.z_m,
                                     truth.pose.yaw_rad * 180 / M_PI, truth.target_object_id, result.place_object_id);
    }
  }
  if (score.place_ok && !truth.stack_on_object_id.empty()) {
    auto below = poses.find(truth.stack_on_object_id);
    if (below != poses.end()) {
      const double offset = (moved - below->second.position_m.head<2>()).norm();
      if (offset > 0.5 * object->boxes.front().half_extents_m.x()) {
        score.place_ok = false;
        score.reason = absl::StrFormat("place: centre %.3f m off the block below (%s), it would topple", offset,
                                       truth.stack_on_object_id);
      }
    }
  }
  return score;
}

}  // namespace exs2d::grounding::testing
