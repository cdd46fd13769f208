// The `fake` ArmBackend: instant and deterministic, for other services' tests (orchestrator, gateway
// adapters). Not a simulator: no physics, no collisions, no wall-clock time.
//
// ExecuteRound walks the round's shared clock instantly: at every waypoint / gripper-action time (merged over
// the arms) each commanded arm's joints jump to its trajectory position at that time (linear interpolation
// between its own waypoints), the suction events at that time apply, and progress is reported with
// elapsed_s = that time minus the start (simulated seconds). Without cancel or e-stop every arm ends on its
// final waypoint. Suction on -> kHolding the object that `object_under_tool` names (default: a synthetic id
// "object_1", "object_2", ... per suction-on), or kSuctionOn when it names none; suction off -> kReleased.
//
// Faults for tests: FailNextRound(arm, reason) makes that arm kFaulted in the next round (it does not move,
// the others do; status OK) and leaves it faulted; SetArmFaulted(arm, reason) faults it now; SetFaultPersists
// makes ResetFault fail with FAILED_PRECONDITION; FailNextCall(status) makes the next GetArmStates /
// ExecuteRound / Capture return that status (e.g. UNAVAILABLE). EmergencyStop latches every arm until
// ResetFault. Every executed round command is recorded.
//
// Capture: a synthetic frame from the camera model: depth of a flat table plane z = table_height_m seen by
// the pinhole camera (0 where the ray misses the plane or leaves the depth range), uniform gray color.
//
// Units and frames: SI, world frame (see arm_backend.h).
//
// Thread-safety: all methods are thread-safe; the progress callback runs without the internal lock held, so
// it may call EmergencyStop or GetArmStates. One ExecuteRound at a time (a second gets FAILED_PRECONDITION).
//
// Status codes: Create: INVALID_ARGUMENT for bad options (naming the field). ExecuteRound: NOT_FOUND (unknown
// arm), INVALID_ARGUMENT (duplicate arm, wrong joint count, non-finite or out-of-limit values, times not
// increasing, gripper actions out of order), FAILED_PRECONDITION (e-stopped, faulted, busy, first waypoint
// not at the current joints). ResetFault: NOT_FOUND for an unknown arm, FAILED_PRECONDITION for a persisting
// fault. Fault-injection helpers return NOT_FOUND for an unknown arm.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_FAKE_FAKE_ARM_BACKEND_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_FAKE_FAKE_ARM_BACKEND_H_

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway::fake {

// Tool frame pose in the arm BASE frame for joint angles (rad). Must be thread-safe.
using ToolPoseFn = std::function<Eigen::Isometry3d(const Eigen::VectorXd& joints_rad)>;
// Id of the object under the tool when suction turns on ("" = nothing there).
using ObjectUnderToolFn =
    std::function<std::string(absl::string_view arm, const Eigen::Isometry3d& tool_pose_world)>;

struct FakeArmOptions {
  std::string name;                      // Unique, non-empty.
  std::vector<std::string> joint_names;  // Defines the joint count (>= 1).
  Eigen::VectorXd initial_joints_rad;    // Empty = zeros.
  Eigen::VectorXd lower_limits_rad;      // Both empty = unlimited.
  Eigen::VectorXd upper_limits_rad;
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  ToolPoseFn tool_pose_in_base;  // Empty: the tool pose is the base pose.
};

struct FakeArmBackendOptions {
  std::vector<FakeArmOptions> arms;  // Cell order, at least one.
  CameraModel camera;
  double table_height_m = 0.0;
  std::array<uint8_t, 3> table_color_rgb = {128, 128, 128};
  ObjectUnderToolFn object_under_tool;  // Empty = synthetic ids.
  std::function<absl::Time()> clock;    // Capture time; empty = absl::Now.
  // The first waypoint must be within this of the current joints (catches callers planning from stale state).
  double start_tolerance_rad = 1e-3;
};

class FakeArmBackend final : public ArmBackend {
 public:
  static absl::StatusOr<std::unique_ptr<FakeArmBackend>> Create(const FakeArmBackendOptions& options);

  // Two 6-joint arms "left" / "right" with the default cell's base poses and top-down camera (mirroring
  // deploy/cells/sim_default.yaml), for tests that need a ready-made cell. Production wiring passes the cell
  // config instead.
  static FakeArmBackendOptions TwoArmTestCellOptions();

  absl::string_view backend_name() const override { return "fake"; }
  absl::StatusOr<std::vector<ArmStatus>> GetArmStates() override;
  absl::StatusOr<CapturedFrame> Capture() override;
  absl::StatusOr<RoundResult> ExecuteRound(const RoundCommand& command, const std::atomic<bool>& cancel,
                                           const ProgressCallback& progress) override;
  absl::Status EmergencyStop(absl::string_view reason) override;
  absl::Status ResetFault(absl::string_view arm) override;

  // Fault injection and test set-up.
  absl::Status FailNextRound(absl::string_view arm, absl::string_view reason);
  absl::Status SetArmFaulted(absl::string_view arm, absl::string_view reason);
  absl::Status SetFaultPersists(absl::string_view arm, bool persists);
  void FailNextCall(const absl::Status& status);
  absl::Status SetJointPositions(absl::string_view arm, const Eigen::VectorXd& joints_rad);
  void SetObjectUnderTool(ObjectUnderToolFn object_under_tool);

  // Every round command ExecuteRound accepted (after validation), in order.
  std::vector<RoundCommand> executed_rounds() const;

 private:
  struct Arm {
    FakeArmOptions options;
    Eigen::VectorXd joints;
    GripperStatus gripper = GripperStatus::kReleased;
    std::string held_object_id;
    bool moving = false;
    bool faulted = false;
    bool fault_persists = false;
    std::string fault_reason;
    bool e_stopped = false;
    std::string e_stop_reason;
    std::optional<std::string> fail_next_round;
  };

  explicit FakeArmBackend(const FakeArmBackendOptions& options) : options_(options) {}

  absl::StatusOr<int> ArmIndexLocked(absl::string_view name) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  ArmStatus SnapshotLocked(const Arm& arm) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  std::vector<ArmStatus> SnapshotAllLocked() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  std::optional<absl::Status> TakeInjectedFailureLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status ValidateLocked(const RoundCommand& command, std::vector<int>* indices) const
      ABSL_SHARED_LOCKS_REQUIRED(mu_);
  void ApplySuctionLocked(Arm& arm, bool on) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const FakeArmBackendOptions options_;
  mutable absl::Mutex mu_;
  std::vector<Arm> arms_ ABSL_GUARDED_BY(mu_);
  ObjectUnderToolFn object_under_tool_ ABSL_GUARDED_BY(mu_);
  int next_synthetic_object_ ABSL_GUARDED_BY(mu_) = 1;
  std::optional<absl::Status> fail_next_call_ ABSL_GUARDED_BY(mu_);
  std::vector<RoundCommand> executed_rounds_ ABSL_GUARDED_BY(mu_);
  bool round_active_ ABSL_GUARDED_BY(mu_) = false;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace exs2d::arm_gateway::fake

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_FAKE_FAKE_ARM_BACKEND_H_
