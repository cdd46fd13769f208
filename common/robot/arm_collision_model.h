// Collision geometry of one arm, built ONCE from a RobotModel and shared (read-only) by every checker and
// thread: one FCL 0.7 shape per URDF collision element (fcl::Capsuled / fcl::Boxd), the list of
// self-collision pairs to test, and per-shape bounding radii for cheap culling.
//
// Padding (ArmCollisionOptions::padding_m) grows the shapes used against other arms and the environment only;
// self-collision pairs use the unpadded shapes.
//
// Self-collision pairs: every pair of shapes on different bodies, except
//   - bodies joined directly by one joint (adjacent; fixed joints are already merged into bodies),
//   - the link pairs listed in ArmCollisionOptions::disabled_link_pairs,
//   - pairs that keep one constant, positive distance in every pose (found at Create by sampling 256 poses
//     with a fixed seed): they can never collide.
//
// Frames and units: shape poses in their body frame (see RobotModel), meters.
//
// Thread-safety: immutable after Create; safe to share across threads (FCL geometry is only read).
//
// Status codes: Create returns INVALID_ARGUMENT for a null model, a negative padding, a disabled pair naming
// a link that is not in the model, a tool box without a name or with a non-positive size, or an arm without
// any collision shape.
#ifndef EXS2D_COMMON_ROBOT_ARM_COLLISION_MODEL_H_
#define EXS2D_COMMON_ROBOT_ARM_COLLISION_MODEL_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "common/robot/robot_model.h"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace exs2d::robot {

struct ArmCollisionOptions {
  // Added to every capsule radius and to each half extent of every box of the arm (m, >= 0): a safety margin
  // against the OTHER arm and the environment (table, obstacles, scene boxes). Pairs within one arm (self
  // collision, and the arm's held object against its own links) are always tested unpadded: their clearance
  // is fixed by the kinematics, and padding them only made folded poses near the base read as collisions.
  double padding_m = 0.0;
  // Further link-name pairs never tested against each other (self-collision only).
  std::vector<std::pair<std::string, std::string>> disabled_link_pairs;
  // Boxes fixed to the tool body besides the URDF's geometry, posed in the TOOL frame: a parallel gripper's
  // fingers, open (common/cell builds them from the cell's end_effector). Reported as "<arm>/<name>"; like
  // every shape of the tool body, never tested against the arm's own held object (it is held between them).
  struct ToolBox {
    std::string name;
    Eigen::Isometry3d in_tool = Eigen::Isometry3d::Identity();  // Box centre and axes.
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();           // Full extents, each > 0.
  };
  std::vector<ToolBox> tool_boxes;
};

class ArmCollisionModel final {
 public:
  // One FCL shape with what culling needs.
  struct Shape {
    int body = 0;
    std::string link_name;
    ShapeType type = ShapeType::kCapsule;
    Eigen::Isometry3d in_body = Eigen::Isometry3d::Identity();
    double radius = 0.0;                                   // Capsule radius incl. padding.
    double half_length = 0.0;                              // Capsule half core length.
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // Box half extents incl. padding.
    double bounding_radius = 0.0;                          // Sphere around the shape origin enclosing it.
    std::shared_ptr<const fcl::CollisionGeometry<double>> geometry;
    // The same without padding, for the self-collision pairs (equal to the above when padding_m is 0).
    double self_radius = 0.0;
    Eigen::Vector3d self_half_extents = Eigen::Vector3d::Zero();
    double self_bounding_radius = 0.0;
    std::shared_ptr<const fcl::CollisionGeometry<double>> self_geometry;
  };

  static absl::StatusOr<std::unique_ptr<ArmCollisionModel>> Create(std::shared_ptr<const RobotModel> robot,
                                                                  const ArmCollisionOptions& options = {});

  const RobotModel& robot() const { return *robot_; }
  const std::shared_ptr<const RobotModel>& robot_ptr() const { return robot_; }
  const std::vector<Shape>& shapes() const { return shapes_; }
  // Index pairs into shapes() tested for self-collision.
  const std::vector<std::pair<int, int>>& self_pairs() const { return self_pairs_; }
  double padding_m() const { return padding_m_; }

 private:
  ArmCollisionModel() = default;

  std::shared_ptr<const RobotModel> robot_;
  std::vector<Shape> shapes_;
  std::vector<std::pair<int, int>> self_pairs_;
  double padding_m_ = 0.0;
};

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_ARM_COLLISION_MODEL_H_
