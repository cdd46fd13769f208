// One simulated robot cell: a MuJoCo world with the cell's arms, table, obstacles and camera, reset per
// episode with that episode's objects, executing rounds of synchronized joint trajectories with suction
// events, and rendering the top-down RGB-D camera.
//
// Physics: MuJoCo 2.2.2, Euler integration at physics.timestep_s. Each arm joint has a position actuator
// (gain joint_position_gain) and a velocity actuator (joint_velocity_gain) fed with the interpolated
// trajectory's position and slope at the control rate; gravity and Coriolis forces on the arms are
// compensated exactly (as the real controller does), so the arms track within a fraction of a millimetre
// at rest. Objects are free bodies with real contact and friction: an off-centre place on a stack topples.
// Suction: while an arm's suction is on and it holds nothing, the nearest movable object whose surface is
// within suction_attach_distance_m of the cup tip is gripped by activating a weld that keeps the current
// relative pose (Ravens' behaviour, grippers.py); suction off releases it.
// A cloth (SimObjectSpec::cloth): suction welds the node nearest the tip rigidly; both cups may hold one
// cloth, each its own node. Its state is its centre node's pose lowered by the node radius; its four corner
// nodes are reported as extra ObjectStates under cloth.corner_state_ids; a round settles only when every
// node moves slower than settle_linear_speed_m_per_s as well.
// Parallel gripper (SimArmSpec::has_parallel_gripper): no weld. A tool event drives the two finger actuators
// closed (on) or open (off) and holds the round's clock for the gripper's settle_s (every arm keeps its
// setpoint; the Pro 630 driver likewise waits for its gripper before any arm moves on); the object is held
// only by the pads' contact friction. An arm reports as held the movable object both of its pads touch. A
// round whose first event on a gripper arm is a close opens that gripper first if it was left closed.
//
// Frames and units: world frame (docs/architecture.md §4), SI, joints in the URDF order (robot angles in
// rad).
//
// Thread-safety: every method may be called from any thread; calls that step, reset or render one world are
// serialised by an internal mutex (ExecuteRound holds it for the whole round). ArmStates/GetArmState never
// wait for a round: they read a snapshot that the round refreshes under a short lock every control period
// (joints, velocities, tool pose, `moving`). Different worlds share nothing but process-wide setup locks and
// run in parallel. The progress callback runs on the calling thread with the world locked: it must not call
// back into the same world except for ArmStates/GetArmState. Rendering uses the world's own OSMesa context,
// created on first Capture (see SimRenderer for the threading model); Capture waits for a running round.
//
// Stop: when the stop flag or the e-stop latch is seen (before every physics step), the setpoints freeze at
// the measured joints and the arms brake on the real dynamics until every joint is slower than
// physics.stop_rest_speed_rad_per_s (RoundResult::stop_to_rest_s, simulated); their velocities are then
// zeroed, so the state reads show arms at rest. Suction is left as it is (a held block is not dropped).
//
// Fault injection (SimWorldConfig::fault_injection, a test hook): the named arm faults halfway through its
// trajectory in the first round it moves in once after_rounds rounds completed since Reset; it holds where
// it is, its suction turns off (the object drops), ArmState::faulted/fault_reason ("injected fault ...")
// are set until the next Reset, and rounds that move it fail with FAILED_PRECONDITION.
//
// Errors: Create: INVALID_ARGUMENT naming the bad config field (URDF, home joints, camera, physics...).
// Reset: INVALID_ARGUMENT naming the bad object field. ExecuteRound: NOT_FOUND for an unknown arm (issue 17
// point 10: one code for it in every RPC); INVALID_ARGUMENT for a duplicate arm, a wrong joint count, a
// non-increasing time, a joint outside its limits or a round longer than max_round_duration_s;
// FAILED_PRECONDITION while the stop latch is set or for a round moving a faulted arm; INTERNAL if the
// simulation diverges (the world should then be reset). Capture: INTERNAL when rendering fails.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_WORLD_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_WORLD_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "services/arm_gateway/backends/sim/mujoco_model.h"
#include "services/arm_gateway/backends/sim/sim_renderer.h"
#include "services/arm_gateway/backends/sim/sim_types.h"
#include "services/arm_gateway/backends/sim/urdf_chain.h"

namespace exs2d::arm_gateway::sim {

// Static description of one arm as simulated.
struct SimArmInfo {
  std::string name;
  std::vector<std::string> joint_names;
  std::vector<double> lower_limits_rad;     // -inf for unlimited joints
  std::vector<double> upper_limits_rad;
  std::vector<double> max_velocities_rad_per_s;  // 0 when the URDF gives none
  std::vector<double> park_joints_rad;
  Pose base_pose;
};

class SimWorld final {
 public:
  // Parses the URDFs, validates the config and builds an empty world (no objects) with the arms at their park
  // pose.
  static absl::StatusOr<std::unique_ptr<SimWorld>> Create(const SimWorldConfig& config);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Rebuilds the world with these objects at their poses, arms at their park pose, suction off, time 0.
  // `seed` seeds the camera noise. The previous state is kept when the objects are invalid.
  absl::Status Reset(const std::vector<SimObjectSpec>& objects, std::uint64_t seed);

  // Runs one round: every listed arm follows its trajectory, suction events fire at their times, then the
  // world settles (see RoundResult::settled). `progress` (may be empty) is called every
  // physics.feedback_period_s of simulated time and once at the end. `stop` (may be null) is polled every
  // physics step; when it becomes true (or the e-stop latch is set) the arms brake to rest (suction
  // unchanged; see Stop above) and the round returns with stopped = true and stop_to_rest_s.
  absl::StatusOr<RoundResult> ExecuteRound(const RoundCommand& command, const ProgressCallback& progress = {},
                                           const std::atomic<bool>* stop = nullptr);

  // E-stop latch, lock-free and callable from any thread (also while ExecuteRound runs on another): a running
  // round stops within one physics step as with the stop flag, and every later ExecuteRound fails with
  // FAILED_PRECONDITION until ClearStopLatch. The world state (poses, held objects) is kept.
  void LatchStop() { stop_latched_.store(true); }
  void ClearStopLatch() { stop_latched_.store(false); }
  bool stop_latched() const { return stop_latched_.load(); }

  // Renders the configured camera.
  absl::StatusOr<RgbdFrame> Capture();
  // Renders an arbitrary camera (tests, debugging); its size must not exceed the configured camera's.
  absl::StatusOr<RgbdFrame> CaptureWith(const SimCameraSpec& camera);

  std::vector<ArmState> ArmStates() const;
  absl::StatusOr<ArmState> GetArmState(absl::string_view arm) const;
  std::vector<ObjectState> ObjectStates() const;
  absl::StatusOr<ObjectState> GetObjectState(absl::string_view object_id) const;
  std::vector<SimArmInfo> ArmInfos() const;
  const SimWorldConfig& config() const { return config_; }
  double sim_time_s() const;
  // The MJCF document of the current episode (debugging: load it in MuJoCo's viewer).
  std::string mjcf() const;

 private:
  struct ArmRuntime {
    int dof = 0;
    std::vector<int> qpos_adr;
    std::vector<int> dof_adr;
    std::vector<int> position_actuator;
    std::vector<int> velocity_actuator;
    int tool_body = -1;
    int tip_site = -1;
    std::vector<int> weld_per_object;  // -1 for fixed objects (and for every object on a gripper arm)
    bool suction_on = false;           // gripper: fingers commanded closed
    bool gripper = false;              // a parallel gripper instead of the cup
    int finger_actuator[2] = {-1, -1};
    int finger_qpos_adr[2] = {-1, -1};
    int finger_geom[2] = {-1, -1};
    double finger_open_m = 0.0;  // each finger's joint value when open (stroke / 2)
    double gripper_settle_s = 0.0;
    int held_object = -1;
    int held_node = -1;  // the cloth node gripped, when held_object is a cloth
    // Per object: a cloth's node welds (node i * count + j), empty for other objects.
    std::vector<std::vector<int>> cloth_node_welds;
    std::vector<double> setpoint;
    bool moving = false;
    bool faulted = false;
    std::string fault_reason;
  };
  struct ObjectRuntime {
    int body = -1;
    int dof_adr = -1;  // free joint; -1 for fixed objects
    std::vector<int> geoms;
    std::vector<int> cloth_nodes;  // a cloth's node bodies (i * count + j); body is the centre one
  };
  // Per-arm piecewise-linear setpoint generator of one round.
  struct ArmPlan {
    std::vector<double> times;
    std::vector<std::vector<double>> points;
  };

  SimWorld(const SimWorldConfig& config, std::vector<UrdfChain> chains);

  absl::Status RebuildLocked(const std::vector<SimObjectSpec>& objects, std::uint64_t seed)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status ValidateCommandLocked(const RoundCommand& command) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // `hold`: the round's clock is held (a gripper is moving): setpoints at t, no velocity feed-forward.
  void ApplySetpointsLocked(double t, const std::vector<ArmPlan>& plans, const std::vector<bool>& has_plan,
                            bool hold) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void SetSuctionLocked(int arm, bool on) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void TryGripLocked(int arm) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Parallel gripper: the movable object both pads touch (held_object), or none.
  void UpdateFingerGraspLocked(int arm) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // `node` >= 0: the cloth node of `object` to weld (rigidly) instead of the object's body.
  void AttachLocked(int arm, int object, int node = -1) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void ReleaseLocked(int arm) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The stop brake, per dof: viscous damping (N m s/rad) up to a torque limit (N m).
  struct BrakeTorques {
    std::vector<double> damping;
    std::vector<double> limit_n_m;
  };
  void PhysicsStepLocked(const BrakeTorques* brake = nullptr) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  bool AtRestLocked() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  ArmState ArmStateLocked(int arm) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Copies every arm's state into the snapshot the state reads serve.
  void PublishArmStatesLocked() ABSL_SHARED_LOCKS_REQUIRED(mu_) ABSL_LOCKS_EXCLUDED(snapshot_mu_);
  // Brakes the arms after a stop (setpoints at the measured joints) until they rest; returns the time taken.
  absl::StatusOr<double> BrakeLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status CheckPhysicsLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  ObjectState ObjectStateLocked(int object) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Corner `corner` (SimClothSpec::corner_state_ids order) of cloth `object`: its node's pose and velocity.
  ObjectState ClothCornerStateLocked(int object, int corner) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  absl::StatusOr<RgbdFrame> CaptureLocked(const SimCameraSpec& camera) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const SimWorldConfig config_;
  const std::vector<UrdfChain> chains_;

  mutable absl::Mutex mu_;
  std::vector<SimObjectSpec> objects_ ABSL_GUARDED_BY(mu_);
  std::string mjcf_ ABSL_GUARDED_BY(mu_);
  MjModelPtr model_ ABSL_GUARDED_BY(mu_);
  MjDataPtr data_ ABSL_GUARDED_BY(mu_);
  std::vector<ArmRuntime> arms_ ABSL_GUARDED_BY(mu_);
  std::vector<ObjectRuntime> object_rt_ ABSL_GUARDED_BY(mu_);
  std::mt19937_64 noise_rng_ ABSL_GUARDED_BY(mu_);
  std::unique_ptr<SimRenderer> renderer_ ABSL_GUARDED_BY(mu_);
  bool renderer_needs_model_ ABSL_GUARDED_BY(mu_) = true;
  bool constraint_overflow_logged_ ABSL_GUARDED_BY(mu_) = false;
  int completed_rounds_ ABSL_GUARDED_BY(mu_) = 0;   // since the last Reset
  bool fault_injected_ ABSL_GUARDED_BY(mu_) = false;  // this episode's injected fault has fired
  std::atomic<bool> stop_latched_{false};

  // Innermost lock: taken for a copy, never while waiting for anything else.
  mutable absl::Mutex snapshot_mu_ ABSL_ACQUIRED_AFTER(mu_);
  std::vector<ArmState> arm_snapshot_ ABSL_GUARDED_BY(snapshot_mu_);
};

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_WORLD_H_
