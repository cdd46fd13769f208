#include "sim/tasks/scene_text.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "sim/tasks/footprint_sampler.h"

namespace exs2d::sim::tasks {
namespace {

absl::string_view Article(absl::string_view noun_phrase) {
  return !noun_phrase.empty() &&
                 absl::string_view("aeiouAEIOU").find(noun_phrase.front()) != absl::string_view::npos
             ? "an"
             : "a";
}

}  // namespace

domain::SceneDescription DescribeScene(const Episode& episode, const ObjectPoseMap& poses) {
  domain::SceneDescription scene;
  std::vector<std::string> phrases;
  for (const TaskObject& object : episode.objects) {
    auto it = poses.find(object.id);
    const ObjectPose3 pose = it != poses.end() ? it->second : PoseFromSe2(object.pose, object.z_m);
    const Footprint footprint = FootprintOf(object.boxes);
    domain::Se2Pose frame{pose.position_m.x(), pose.position_m.y(), YawOf(pose.orientation)};
    const OrientedRect rect = PlaceFootprint(footprint, frame);

    domain::SceneObject scene_object;
    scene_object.id = object.id;
    scene_object.category = object.category;
    scene_object.color = object.color;
    scene_object.label = object.label;
    scene_object.pose = {rect.center_m.x(), rect.center_m.y(), frame.yaw_rad};
    scene_object.size_x_m = 2.0 * footprint.half_extents_m.x();
    scene_object.size_y_m = 2.0 * footprint.half_extents_m.y();
    scene_object.size_z_m = object.height_m;
    scene_object.top_height_m = pose.position_m.z() + object.height_m;
    scene.objects.push_back(scene_object);
    phrases.push_back(absl::StrFormat("%s %s at (%.3f, %.3f)", Article(object.description),
                                      object.description, rect.center_m.x(), rect.center_m.y()));
  }
  scene.text = phrases.empty()
                   ? "The table is empty."
                   : absl::StrCat("On the table (x, y in meters): ", absl::StrJoin(phrases, "; "), ".");
  return scene;
}

domain::SceneDescription DescribeScene(const Episode& episode) { return DescribeScene(episode, {}); }

}  // namespace exs2d::sim::tasks
