#include "common/robot/collision_types.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::robot {

HeldObject HeldObject::BelowTool(const Eigen::Vector3d& size_m, double yaw_in_tool_rad, std::string name) {
  HeldObject held;
  held.name = std::move(name);
  held.size_m = size_m;
  held.box_in_tool = Eigen::Isometry3d::Identity();
  held.box_in_tool.translation() = Eigen::Vector3d(0.0, 0.0, size_m.z() / 2.0);
  held.box_in_tool.linear() = Eigen::AngleAxisd(yaw_in_tool_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return held;
}

std::string HeldBodyName(const std::string& arm, const std::string& held_name) {
  return absl::StrCat(arm, "/held:", held_name);
}

bool CoversXy(const BoxObstacle& box, const Eigen::Vector3d& point) {
  const Eigen::Vector3d local = box.pose_in_world.inverse() * point;
  return std::abs(local.x()) <= box.size_m.x() / 2 && std::abs(local.y()) <= box.size_m.y() / 2;
}

HeldObject GraspedAsSeen(const Eigen::Isometry3d& tool_in_world, const BoxObstacle& box) {
  HeldObject held;
  held.name = box.name;
  held.box_in_tool = tool_in_world.inverse() * box.pose_in_world;
  held.size_m = box.size_m;
  return held;
}

HeldObject RaisedBottom(HeldObject held, double clearance_m) {
  const Eigen::Vector3d tool_z_in_box = held.box_in_tool.rotation().transpose() * Eigen::Vector3d::UnitZ();
  int axis = 0;
  tool_z_in_box.cwiseAbs().maxCoeff(&axis);
  const double cut = std::min(clearance_m, 0.5 * held.size_m[axis]);
  held.size_m[axis] -= cut;
  held.box_in_tool.translation() -= 0.5 * cut * Eigen::Vector3d::UnitZ();
  return held;
}

std::set<std::string> SideTouchingBoxes(const CollisionReport& report, const std::string& held_body,
                                        const Eigen::Vector3d& held_centre_in_world,
                                        const std::vector<BoxObstacle>& candidates) {
  // Several boxes may share a name (an object's parts): a name counts as under or over the held object when
  // any of its boxes is.
  std::map<std::string, bool> covers_centre;
  for (const BoxObstacle& box : candidates) {
    covers_centre[box.name] = covers_centre[box.name] || CoversXy(box, held_centre_in_world);
  }
  std::set<std::string> touched;
  for (const CollisionContact& contact : report.contacts) {
    const std::string* other = contact.body_a == held_body   ? &contact.body_b
                               : contact.body_b == held_body ? &contact.body_a
                                                             : nullptr;
    if (other == nullptr) continue;
    auto box = covers_centre.find(*other);
    if (box == covers_centre.end() || box->second) continue;
    touched.insert(*other);
  }
  return touched;
}

}  // namespace exs2d::robot
