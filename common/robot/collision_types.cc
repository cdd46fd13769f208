#include "common/robot/collision_types.h"

#include <utility>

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

}  // namespace exs2d::robot
