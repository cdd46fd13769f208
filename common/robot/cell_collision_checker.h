// Collision checker for a cell of one or more arms (normally the dual-arm cell: "left", "right") among
// static boxes (table, fixtures, scene objects), with optional held objects. It is the OMPL validity
// checker's hot path (coordinator) and the arm gateway safety layer's pre-motion check.
//
// State layout: the joint positions of every arm, concatenated in the order of the `arms` given to Create
// (dual-arm: [q_left(6), q_right(6)] = 12-D), rad. Joint limits are NOT checked here (the planner's state
// space bounds do that; RobotModel::ValidateJointPositions for the safety layer).
//
// Pairs tested (each can be switched off in CollisionCheckerOptions):
//   self:        within one arm, ArmCollisionModel::self_pairs() (adjacent bodies skipped);
//                its held object against its own links except the tool body; always unpadded shapes;
//   arm-arm:     every shape (and held object) of one arm against every shape (and held object) of another,
//                except for one object held by two arms (both HeldObject::name equal and non-empty: a tray
//                by both handles): its two copies are one body, and neither is checked against the other
//                holder's tool body (the cup or fingers that grip it);
//   environment: every arm shape and held object against every box, EXCEPT the arm's base body (body 0),
//                which stands on the table by construction, and the arms a box names in
//                BoxObstacle::touching_arms (a frozen arm resting against it);
//   envelope:    (only when CollisionCheckerOptions::tool_envelope is set) every arm's tool tip inside it.
// A pair whose bounding spheres (or sphere vs box) are apart is rejected before calling FCL (libccd GJK).
// Touching without penetration may count as either; keep tolerances in the geometry (padding) or the boxes.
//
// Frames and units: world frame, meters. Geometry (FCL objects) is built once in Create and shared read-only;
// each query computes its own transforms on the stack, so every query method is const and THREAD-SAFE.
// Cost: about 2.3 us CPU per 12-D state against 21 boxes (common/robot benchmark, collision-free states, so
// every pair is tested); a new checker (other obstacles or held objects) costs about 5 us to Create: the
// arms' ArmCollisionModel is shared, only boxes and pair lists are built.
//
// Status codes: Create returns INVALID_ARGUMENT for no arms, a null model, duplicate or empty arm names, a
// box or held object with a non-positive or non-finite size, or a non-finite pose, or a box naming an unknown
// arm in touching_arms. Check / MinimumDistance return INVALID_ARGUMENT for a state of the wrong size or with
// non-finite values.
#ifndef EXS2D_COMMON_ROBOT_CELL_COLLISION_CHECKER_H_
#define EXS2D_COMMON_ROBOT_CELL_COLLISION_CHECKER_H_

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "common/robot/arm_collision_model.h"
#include "common/robot/collision_types.h"

namespace exs2d::robot {

struct ArmPlacement {
  std::string name;                                   // "left", "right".
  std::shared_ptr<const ArmCollisionModel> model;
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  std::optional<HeldObject> held_object;              // Carried for the whole lifetime of this checker.
};

// Name of the pseudo-body reported for a carrying tool beyond HeldObject::max_tool_tilt_rad.
inline constexpr char kCarryTiltBody[] = "carry_tilt_limit";

struct CollisionCheckerOptions {
  bool check_self = true;
  bool check_arm_arm = true;
  bool check_environment = true;
  // When set (world frame, boundary included): a state in which any arm's tool frame origin lies outside
  // this box counts as in collision, reported as the pair ("<arm>/<tool frame>", "safety_envelope").
  // The coordinator sets the cell's safety envelope (common/cell/safety_envelope.h) so that every state it
  // plans through is one the arm gateway accepts. Tested first: it is the cheapest test.
  std::optional<Eigen::AlignedBox3d> tool_envelope;
};

// Name of the pseudo-body reported for a tool tip outside CollisionCheckerOptions::tool_envelope.
inline constexpr char kSafetyEnvelopeBody[] = "safety_envelope";

class CellCollisionChecker final {
 public:
  static absl::StatusOr<std::unique_ptr<CellCollisionChecker>> Create(
      std::vector<ArmPlacement> arms, std::vector<BoxObstacle> environment,
      const CollisionCheckerOptions& options = {});

  ~CellCollisionChecker();

  // Sum of the arms' dof: the length of a state.
  int total_dof() const { return total_dof_; }
  int num_arms() const;
  // Name of arm `arm` (0 <= arm < num_arms(), in Create order).
  const std::string& arm_name(int arm) const;
  // Offset of arm `arm`'s joints in a state.
  int joint_offset(int arm) const;
  const std::vector<BoxObstacle>& environment() const { return environment_; }

  // HOT PATH. `state` points at total_dof() finite values (not validated: OMPL states are well formed).
  // True when no tested pair collides. Stops at the first collision.
  bool IsCollisionFree(const double* state) const;
  // Same, but a state of the wrong size or with non-finite values is reported as not collision-free.
  bool IsCollisionFree(const Eigen::Ref<const Eigen::VectorXd>& state) const;

  // Every colliding pair (or only the first when find_all is false), with names; for logs and the safety
  // layer's error messages.
  absl::StatusOr<CollisionReport> Check(const Eigen::Ref<const Eigen::VectorXd>& state,
                                        bool find_all = true) const;

  // Smallest distance (m) between any tested pair; 0 when any pair collides. Slower than IsCollisionFree
  // (exact FCL distance on the pairs that culling cannot rule out).
  absl::StatusOr<double> MinimumDistance(const Eigen::Ref<const Eigen::VectorXd>& state) const;

  // Straight joint-space segment from `from` to `to` (both total_dof() values), checked at both ends and at
  // intermediate states no more than max_step_rad apart in any joint. Hot path (no validation).
  bool IsSegmentCollisionFree(const double* from, const double* to, double max_step_rad) const;

  // A joint-space path (waypoints, each total_dof() values) checked segment by segment as above; for the
  // safety layer's pre-motion check. INVALID_ARGUMENT for a bad waypoint (index named) or max_step_rad <= 0.
  struct PathCheck {
    bool collision_free = true;
    int segment = -1;          // First colliding segment (from waypoint `segment` to `segment + 1`).
    double fraction = 0.0;     // Position along that segment, in [0, 1].
    CollisionReport report;    // What collides there.
  };
  absl::StatusOr<PathCheck> CheckPath(const std::vector<Eigen::VectorXd>& waypoints, double max_step_rad) const;

 private:
  struct ArmEntry;
  struct BoxEntry;
  struct WorldShapes;

  CellCollisionChecker();
  absl::Status ValidateState(const Eigen::Ref<const Eigen::VectorXd>& state) const;
  void ComputeWorldShapes(const double* state, WorldShapes* out) const;
  // Runs the tested pairs that survive culling through the exact test; `on_collision(a, b, kind)` (global
  // shape or box indices) returns false to stop. Returns true when no pair collided.
  // `on_collision(a, b, kind)`: kinds kEnvelope and kCarryTilt have a = arm index, b = -1.
  enum class PairKind { kShapes, kShapeBox, kEnvelope, kCarryTilt };
  template <typename OnCollision>
  bool RunCollisionPairs(const WorldShapes& shapes, OnCollision&& on_collision) const;

  struct ShapeEntry;
  std::vector<ArmEntry> arms_;
  std::vector<ShapeEntry> shapes_;  // Every arm shape and held object, global index.
  std::vector<BoxEntry> boxes_;
  std::vector<std::pair<int, int>> self_pairs_;     // Global shape indices, same arm.
  std::vector<std::pair<int, int>> arm_arm_pairs_;  // Global shape indices, different arms.
  std::vector<int> environment_shapes_;             // Global shape indices tested against every box.
  std::vector<BoxObstacle> environment_;
  CollisionCheckerOptions options_;
  int total_dof_ = 0;
  int total_shapes_ = 0;
};

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_CELL_COLLISION_CHECKER_H_
