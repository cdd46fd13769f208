#include "services/arm_gateway/backends/sim/urdf_chain.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway::sim {
namespace {

Pose ToPose(const urdf::Pose& p) {
  Pose pose;
  pose.position_m = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  pose.orientation = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized();
  return pose;
}

absl::Status ReadLinkBody(const urdf::Link& link, UrdfChainLink* out) {
  out->name = link.name;
  if (link.inertial) {
    const urdf::Inertial& in = *link.inertial;
    out->inertial.present = true;
    out->inertial.mass_kg = in.mass;
    out->inertial.frame = ToPose(in.origin);
    out->inertial.inertia_kg_m2 << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  }
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    UrdfCollision c;
    c.name = collision->name;
    c.pose = ToPose(collision->origin);
    switch (collision->geometry->type) {
      case urdf::Geometry::CYLINDER: {
        const auto& cyl = static_cast<const urdf::Cylinder&>(*collision->geometry);
        c.shape = UrdfCollision::Shape::kCapsule;
        c.radius_m = cyl.radius;
        c.length_m = cyl.length;
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(*collision->geometry);
        c.shape = UrdfCollision::Shape::kBox;
        c.size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(*collision->geometry);
        c.shape = UrdfCollision::Shape::kSphere;
        c.radius_m = sphere.radius;
        break;
      }
      default:
        // Meshes would make contacts 10-50x slower (docs/architecture.md §6); the project's URDFs use primitives only.
        spdlog::warn("URDF link '{}': collision '{}' is not a primitive; ignored by the simulator", link.name,
                     c.name);
        continue;
    }
    out->collisions.push_back(c);
  }
  return absl::OkStatus();
}

}  // namespace

int UrdfChain::dof() const {
  return static_cast<int>(std::count_if(links.begin(), links.end(), [](const UrdfChainLink& l) { return l.revolute; }));
}

std::vector<std::string> UrdfChain::JointNames() const {
  std::vector<std::string> names;
  for (const UrdfChainLink& l : links) {
    if (l.revolute) names.push_back(l.joint_name);
  }
  return names;
}

absl::StatusOr<UrdfChain> ParseUrdfChain(absl::string_view urdf_xml, absl::string_view base_link,
                                         absl::string_view tool_link) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(std::string(urdf_xml));
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("urdf: parse failed: ", e.what()));
  }
  if (!model) return absl::InvalidArgumentError("urdf: not a valid URDF document");
  urdf::LinkConstSharedPtr tool = model->getLink(std::string(tool_link));
  if (!tool) return absl::InvalidArgumentError(absl::StrCat("tool_frame: no link '", tool_link, "' in the URDF"));
  if (!model->getLink(std::string(base_link))) {
    return absl::InvalidArgumentError(absl::StrCat("base_link: no link '", base_link, "' in the URDF"));
  }

  // Walk up from the tool to the base, then reverse.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr link = tool; link; link = link->getParent()) {
    path.push_back(link);
    if (link->name == base_link) break;
  }
  if (path.back()->name != base_link) {
    return absl::InvalidArgumentError(
        absl::StrCat("base_link: '", base_link, "' is not an ancestor of tool_frame '", tool_link, "'"));
  }
  std::reverse(path.begin(), path.end());

  UrdfChain chain;
  for (size_t i = 0; i < path.size(); ++i) {
    UrdfChainLink out;
    RETURN_IF_ERROR(ReadLinkBody(*path[i], &out));
    if (i > 0) {
      const urdf::Joint& joint = *path[i]->parent_joint;
      out.joint_name = joint.name;
      out.origin = ToPose(joint.parent_to_joint_origin_transform);
      switch (joint.type) {
        case urdf::Joint::FIXED:
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: {
          out.revolute = true;
          Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
          if (axis.norm() < 1e-9) {
            return absl::InvalidArgumentError(absl::StrCat("urdf: joint '", joint.name, "' has a zero axis"));
          }
          out.axis = axis.normalized();
          if (joint.limits) {
            out.effort_n_m = joint.limits->effort;
            out.velocity_rad_per_s = joint.limits->velocity;
          }
          if (joint.type == urdf::Joint::REVOLUTE && joint.limits) {
            if (!(joint.limits->lower < joint.limits->upper)) {
              return absl::InvalidArgumentError(
                  absl::StrCat("urdf: joint '", joint.name, "' has lower limit >= upper limit"));
            }
            out.limited = true;
            out.lower_rad = joint.limits->lower;
            out.upper_rad = joint.limits->upper;
          } else {
            out.lower_rad = -std::numeric_limits<double>::infinity();
            out.upper_rad = std::numeric_limits<double>::infinity();
          }
          break;
        }
        default:
          return absl::InvalidArgumentError(
              absl::StrCat("urdf: joint '", joint.name, "' on the chain is not revolute, continuous or fixed"));
      }
    }
    chain.links.push_back(std::move(out));
  }
  return chain;
}

}  // namespace exs2d::arm_gateway::sim
