// Kinematic and collision-geometry model of one serial arm, loaded from a URDF (urdfdom).
//
// The model is the chain of joints from a base link to a tool frame (names configurable). Every link that
// hangs off a chain link through fixed joints only (a flange, a tool, a tool tip frame) is merged into the
// moving "body" it is rigidly attached to; other branches are ignored.
//
// Frames and units: every pose returned here is in the BASE LINK frame, SI units (m, rad, m/s, rad/s).
// Joint vectors have dof() entries in chain order (base to tool); for revolute joints the value is the angle
// about the URDF joint axis (for the Pro 630 URDF in deploy/robots/: the robot's own joint angle, no offsets).
//
// Bodies: body 0 is the base; body i (1..dof) is the body moved by chain joint i-1 (0-based joints).
//
// Collision geometry (URDF <collision> elements of every merged link):
//   <cylinder radius=r length=L>  -> CAPSULE of radius r whose core segment has length L along the element's
//                                    local z, centred on its origin (urdfdom 3.0.1 has no <capsule>).
//   <sphere radius=r>             -> capsule with L = 0.
//   <box size="x y z">            -> box (full extents).
//   <mesh>                        -> rejected (INVALID_ARGUMENT): keep collision geometry primitive.
//
// Thread-safety: immutable after Create; every method is const and safe to call concurrently.
//
// Status codes: Create* returns INVALID_ARGUMENT for a URDF that does not parse, a missing base/tool link, a
// tool not below the base, an unsupported joint type (floating, planar), missing or inverted limits, a
// non-positive velocity limit, or a mesh collision element; NOT_FOUND when the URDF file cannot be read.
#ifndef EXS2D_COMMON_ROBOT_ROBOT_MODEL_H_
#define EXS2D_COMMON_ROBOT_ROBOT_MODEL_H_

#include <memory>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace urdf {
class ModelInterface;
}  // namespace urdf

namespace exs2d::robot {

enum class JointType {
  kRevolute,    // Angle about the axis, limited [lower, upper].
  kContinuous,  // Unlimited in the URDF; the model uses [-pi, pi] so planners get finite bounds.
  kPrismatic,   // Translation along the axis (m).
};

struct JointInfo {
  std::string name;
  JointType type = JointType::kRevolute;
  double lower = 0.0;         // rad (m for prismatic).
  double upper = 0.0;         // rad (m for prismatic).
  double max_velocity = 0.0;  // rad/s (m/s for prismatic), > 0.
};

// A URDF link included in the model and where it sits.
struct LinkInfo {
  std::string name;
  int body = 0;                  // Index of the moving body carrying this link.
  Eigen::Isometry3d in_body;     // Link frame in the body frame (identity for the body's own link).
};

enum class ShapeType { kCapsule, kBox };

// One primitive collision shape, rigidly attached to a body.
struct CollisionShape {
  std::string link_name;     // URDF link it came from.
  std::string element_name;  // The <collision name="..."> attribute; may be empty.
  int body = 0;
  ShapeType type = ShapeType::kCapsule;
  Eigen::Isometry3d in_body;  // Shape frame in the body frame; a capsule's segment lies on its local z axis.
  double radius = 0.0;        // Capsule radius (m).
  double length = 0.0;        // Capsule core-segment length (m), >= 0.
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // Box full extents (m).
};

struct RobotModelOptions {
  std::string base_link = "base_link";
  std::string tool_frame = "tool_tip";  // Any link at or below the last joint's child.
};

class RobotModel final {
 public:
  // Parses URDF XML text.
  static absl::StatusOr<std::unique_ptr<RobotModel>> CreateFromUrdfString(absl::string_view urdf_xml,
                                                                           const RobotModelOptions& options);
  // Reads and parses a URDF file (NOT_FOUND when it cannot be read).
  static absl::StatusOr<std::unique_ptr<RobotModel>> CreateFromUrdfFile(const std::string& path,
                                                                         const RobotModelOptions& options);

  const std::string& robot_name() const { return robot_name_; }
  const std::string& base_link() const { return base_link_; }
  const std::string& tool_frame() const { return tool_frame_; }
  int dof() const { return static_cast<int>(joints_.size()); }
  int num_bodies() const { return dof() + 1; }
  const std::vector<JointInfo>& joints() const { return joints_; }
  const std::vector<LinkInfo>& links() const { return links_; }
  const std::vector<CollisionShape>& collision_shapes() const { return shapes_; }
  // Body carrying the tool frame (always dof()).
  int tool_body() const { return dof(); }
  // Tool frame in the last body's frame (constant).
  const Eigen::Isometry3d& tool_in_last_body() const { return tool_in_last_body_; }

  Eigen::VectorXd lower_limits() const;
  Eigen::VectorXd upper_limits() const;
  Eigen::VectorXd max_velocities() const;

  // OK, or INVALID_ARGUMENT naming the joint: wrong size, non-finite value, or outside [lower - tolerance,
  // upper + tolerance].
  absl::Status ValidateJointPositions(const Eigen::Ref<const Eigen::VectorXd>& q,
                                      double tolerance = 1e-9) const;
  bool WithinLimits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance = 1e-9) const;

  // Forward kinematics. q must have dof() finite entries (checked with assert only: hot path).
  // Tool frame pose in the base frame.
  Eigen::Isometry3d ToolPose(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // Pose of every body in the base frame; body_poses must point at num_bodies() elements. No allocation.
  void ComputeBodyPoses(const double* q, Eigen::Isometry3d* body_poses) const;
  // Pose of every link of links() in the base frame, in links() order.
  std::vector<Eigen::Isometry3d> ComputeLinkPoses(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // Pose of one named link (INVALID_ARGUMENT for a link not in links(), or a bad q).
  absl::StatusOr<Eigen::Isometry3d> LinkPose(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             absl::string_view link_name) const;

  // Geometric Jacobian of the tool frame origin in the base frame: 6 x dof, rows 0-2 = linear velocity (m/s),
  // rows 3-5 = angular velocity (rad/s), per unit joint velocity.
  Eigen::MatrixXd Jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  // ToolPose and Jacobian from one forward pass (the IK hot loop). `q` points at dof() values; `jacobian`
  // must be 6 x dof(). No allocation.
  void ToolPoseAndJacobian(const double* q, Eigen::Isometry3d* pose, Eigen::Ref<Eigen::MatrixXd> jacobian) const;

  // Sound reach pre-screen: false only when NO joint configuration (limits ignored) puts the tool frame
  // within `tolerance_m` of `tool_in_base`'s position with its orientation. The bound: the last joint's
  // parent body origin is fixed by the tool pose up to a circle (a point when that joint's offset lies along
  // its axis, as for the Pro 630's wrist), and no farther from the first joint's origin than the joint
  // offsets in between can span (planar runs of parallel joints bounded exactly along their axis; 0.636 m
  // for the Pro 630). Always true for chains with a prismatic joint or fewer than 3 joints.
  bool MayReach(const Eigen::Isometry3d& tool_in_base, double tolerance_m = 1e-3) const;

 private:
  struct ChainJoint {
    Eigen::Isometry3d origin;  // Joint frame in the parent body frame at q = 0.
    Eigen::Vector3d axis;      // Unit axis in the joint frame.
    JointType type = JointType::kRevolute;
    int axis_sign_z = 0;       // +1 / -1 when axis is +z / -z (fast rotation), else 0.
  };

  // *pose = *pose * joint.origin * motion(q).
  static void ApplyJoint(const ChainJoint& joint, double q, Eigen::Isometry3d* pose);
  void PrepareReachScreen();

  RobotModel() = default;
  static absl::StatusOr<std::unique_ptr<RobotModel>> Build(const urdf::ModelInterface& urdf_model,
                                                           const RobotModelOptions& options);

  std::string robot_name_;
  std::string base_link_;
  std::string tool_frame_;
  std::vector<JointInfo> joints_;
  std::vector<ChainJoint> chain_;
  std::vector<LinkInfo> links_;
  std::vector<CollisionShape> shapes_;
  Eigen::Isometry3d tool_in_last_body_ = Eigen::Isometry3d::Identity();
  // MayReach (see PrepareReachScreen).
  bool reach_screen_ = false;
  Eigen::Vector3d reach_shoulder_ = Eigen::Vector3d::Zero();  // First joint's origin (base frame).
  Eigen::Isometry3d reach_last_body_in_tool_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d reach_axial_offset_ = Eigen::Vector3d::Zero();  // Along the last axis, last body frame.
  double reach_radial_offset_m_ = 0.0;
  double reach_m_ = 0.0;
};

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_ROBOT_MODEL_H_
