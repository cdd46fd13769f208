// A serial kinematic chain read from a URDF document (urdfdom): the links from a base link to a tool link,
// each with the joint that moves it, its inertial and its collision primitives. The MuJoCo model builder
// turns it into nested bodies.
//
// Frames and units: every pose is relative to the parent link's frame (the joint origin) or to the link's
// own frame (inertial, collision), meters and radians, as in the URDF.
// Collision convention of this project's URDFs (deploy/robots/pro630.urdf): a <cylinder> is a CAPSULE whose
// `length` is the core segment between the two cap centres.
// Thread-safety: ParseUrdfChain is reentrant; UrdfChain is a plain value.
// Errors: INVALID_ARGUMENT for an unparsable document, a missing link, a base that is not an ancestor of the
// tool, or an unsupported joint type (prismatic, planar, floating) on the chain.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_URDF_CHAIN_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_URDF_CHAIN_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/arm_gateway/backends/sim/sim_types.h"

namespace exs2d::arm_gateway::sim {

struct UrdfCollision {
  enum class Shape { kCapsule, kBox, kSphere };
  std::string name;
  Shape shape = Shape::kBox;
  Pose pose;                       // in the link frame; capsule axis = local z
  double radius_m = 0.0;           // capsule, sphere
  double length_m = 0.0;           // capsule core length
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  // box full extents
};

struct UrdfInertial {
  bool present = false;
  double mass_kg = 0.0;
  Pose frame;                      // centre of mass frame in the link frame
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();  // about the centre of mass, in `frame`
};

struct UrdfChainLink {
  std::string name;
  // The joint connecting this link to the previous one in the chain (empty for the base link).
  std::string joint_name;
  bool revolute = false;           // false: fixed joint (or the base)
  bool limited = false;            // revolute with finite limits (continuous joints are unlimited)
  Pose origin;                     // joint frame in the previous link's frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // in the joint (= this link's) frame, unit
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double effort_n_m = 0.0;         // 0: unspecified
  double velocity_rad_per_s = 0.0; // 0: unspecified
  UrdfInertial inertial;
  std::vector<UrdfCollision> collisions;
};

struct UrdfChain {
  std::vector<UrdfChainLink> links;  // links.front() is the base link, links.back() the tool link
  int dof() const;
  std::vector<std::string> JointNames() const;  // revolute joints, base to tool
};

absl::StatusOr<UrdfChain> ParseUrdfChain(absl::string_view urdf_xml, absl::string_view base_link,
                                         absl::string_view tool_link);

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_URDF_CHAIN_H_
