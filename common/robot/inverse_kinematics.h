// Numeric inverse kinematics for a RobotModel: damped least squares on the 6-D pose error, joint-limit aware
// (every iterate is clamped into the limits), run from several seeds; returns the solution closest to the
// primary seed.
//
// Frames and units: the target is the TOOL frame pose in the robot's BASE frame (convert a world target with
// base_in_world.inverse() * tool_in_world); joints in rad (m for prismatic).
//
// A pose that RobotModel::MayReach rules out (sound geometric bound) is NOT_FOUND at once, without descents.
// Seeds, in order: the primary seed (usually the current joints), the caller's extra seeds, the midpoint of
// the joint limits, then (only if no solution was found yet) `random_restarts` uniform samples drawn from a
// generator seeded with IkOptions::random_seed (deterministic: the same call gives the same answer).
// With return_first_solution = false (default) every deterministic seed is tried and the converged solution
// with the smallest max-norm joint distance to the primary seed wins; revolute joints are shifted by +-2 pi
// toward the primary seed when the shifted value stays within limits.
//
// Thread-safety: immutable after Create; Solve is const and safe to call concurrently.
//
// Status codes: Create: INVALID_ARGUMENT for a null model or bad options (field named). Solve:
// INVALID_ARGUMENT for a seed of the wrong size or non-finite values (seeds outside the limits are clamped
// into them first), NOT_FOUND when no seed converges to within the tolerances (or every converged solution
// was rejected by the `accept` callback).
#ifndef EXS2D_COMMON_ROBOT_INVERSE_KINEMATICS_H_
#define EXS2D_COMMON_ROBOT_INVERSE_KINEMATICS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "common/robot/robot_model.h"

namespace exs2d::robot {

struct IkOptions {
  int max_iterations = 50;                // Per seed (restarts beat long descents here).
  double position_tolerance_m = 1e-4;     // Converged when both errors are below their tolerance.
  double orientation_tolerance_rad = 1e-3;
  double damping = 1e-3;                  // DLS damping lambda (rad-equivalent); > 0.
  double max_joint_step_rad = 0.3;        // Largest joint change per iteration (rad or m).
  double orientation_weight_m = 0.2;      // Length that weighs 1 rad of orientation error against meters.
  int random_restarts = 100;              // >= 0; used only when the deterministic seeds all fail.
  uint32_t random_seed = 1;
  bool return_first_solution = false;     // true: stop at the first converged (and accepted) solution.
};

// Optional filter on candidate solutions (e.g. collision-free); must be thread-safe if Solve is called
// concurrently. Returns true to accept.
using IkAcceptFn = std::function<bool(const Eigen::VectorXd& q)>;

class InverseKinematics final {
 public:
  static absl::StatusOr<std::unique_ptr<InverseKinematics>> Create(std::shared_ptr<const RobotModel> model,
                                                                   const IkOptions& options = {});

  // Joint positions that put the tool frame at tool_in_base.
  absl::StatusOr<Eigen::VectorXd> Solve(const Eigen::Isometry3d& tool_in_base,
                                        const Eigen::VectorXd& primary_seed,
                                        const std::vector<Eigen::VectorXd>& extra_seeds = {},
                                        const IkAcceptFn& accept = nullptr) const;

  // One damped-least-squares descent from `seed` (already within limits). Returns true and sets *solution
  // when it converges. Exposed for callers that manage their own seeds (e.g. reachability maps).
  bool SolveFromSeed(const Eigen::Isometry3d& tool_in_base, const Eigen::VectorXd& seed,
                     Eigen::VectorXd* solution) const;

  const RobotModel& model() const { return *model_; }
  const IkOptions& options() const { return options_; }

 private:
  InverseKinematics(std::shared_ptr<const RobotModel> model, const IkOptions& options);

  std::shared_ptr<const RobotModel> model_;
  IkOptions options_;
};

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_INVERSE_KINEMATICS_H_
