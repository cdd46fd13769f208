#include "services/arm_gateway/backends/sim/sim_task_episode.h"

#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/sim/mjcf_builder.h"
#include "sim/tasks/task_family.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::arm_gateway::sim {
namespace {

Eigen::Quaterniond Yaw(double yaw_rad) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())); }

}  // namespace

absl::StatusOr<std::vector<SimObjectSpec>> SimObjectsFromEpisode(const tasks::Episode& episode) {
  std::vector<SimObjectSpec> out;
  out.reserve(episode.objects.size());
  for (size_t i = 0; i < episode.objects.size(); ++i) {
    const tasks::TaskObject& object = episode.objects[i];
    const tasks::Rgb& c = object.rgb;
    if (c.r < 0 || c.r > 255 || c.g < 0 || c.g > 255 || c.b < 0 || c.b > 255) {
      return absl::InvalidArgumentError(absl::StrCat("objects[", i, "].rgb: components must be in 0..255"));
    }
    SimObjectSpec spec;
    spec.id = object.id;
    spec.movable = object.movable;
    spec.rgba = {c.r / 255.0, c.g / 255.0, c.b / 255.0, 1.0};
    spec.mass_kg = object.mass_kg;
    spec.friction = object.friction;
    spec.suction_pivots = object.suction_pivots;
    if (object.cloth_count > 0) {
      spec.cloth.count = object.cloth_count;
      spec.cloth.spacing_m = object.cloth_spacing_m;
      spec.cloth.node_radius_m = object.cloth_node_radius_m;
      for (int corner = 0; corner < tasks::kClothCorners; ++corner) {
        spec.cloth.corner_state_ids[corner] = tasks::ClothCornerId(object.id, corner);
      }
    }
    spec.pose.position_m = Eigen::Vector3d(object.pose.x_m, object.pose.y_m, object.z_m);
    spec.pose.orientation = Yaw(object.pose.yaw_rad);
    for (const tasks::GeometryBox& box : object.boxes) {
      SimBox b;
      b.pose.position_m = box.center_m;
      b.pose.orientation = Yaw(box.yaw_rad);
      b.size_m = 2.0 * box.half_extents_m;
      b.collides = box.collides;
      spec.boxes.push_back(b);
    }
    out.push_back(std::move(spec));
  }
  // Field names then match the episode's objects[i] indices.
  RETURN_IF_ERROR(ValidateObjects(out));
  return out;
}

tasks::ObjectPoseMap ObjectPoseMapOf(const std::vector<ObjectState>& states) {
  tasks::ObjectPoseMap poses;
  for (const ObjectState& s : states) {
    tasks::ObjectPose3 pose;
    pose.position_m = s.pose.position_m;
    pose.orientation = s.pose.orientation;
    poses[s.id] = pose;
  }
  return poses;
}

absl::StatusOr<tasks::Episode> ResetWorldToTask(SimWorld& world, absl::string_view family, std::uint64_t seed,
                                                tasks::Split split, const tasks::Workspace& workspace) {
  ASSIGN_OR_RETURN(tasks::Episode episode, tasks::GenerateEpisode(family, {seed, split, workspace}));
  ASSIGN_OR_RETURN(std::vector<SimObjectSpec> objects, SimObjectsFromEpisode(episode));
  RETURN_IF_ERROR(world.Reset(objects, seed));
  return episode;
}

}  // namespace exs2d::arm_gateway::sim
