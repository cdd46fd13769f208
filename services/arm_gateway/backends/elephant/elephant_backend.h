// ArmBackend for a cell of Elephant Robotics Pro 630 arms, each driven by its own controller over the
// port-5001 TCP text protocol (Pro630Client). Backend name "elephant".
//
// Start-up (Create, unless disabled): per arm `state_check()`; when not enabled `power_on()` then
// `state_on()` and `state_check()` again.
//
// GetArmStates: `get_angles()`; the tool pose is FK of those joints when a ToolPoseFn is given (wire it to
// common/robot RobotModel::ToolPose), else `get_coords()` (flange) times `tool_in_flange`; then the base
// pose. The hardware cannot tell whether the suction cup (or the closed gripper) holds something: after a
// grasp the gripper reads kSuctionOn (closed, for a parallel gripper) and holding_object stays false. Joint
// velocities are not measured (empty).
//
// ExecuteRound: the arms' trajectories become lock-step steps (RoundTimeline). For each step: `set_angles` to
// every arm that moves, then wait until every one of them is idle AND within arrival_tolerance of its target
// (polling `check_running()` every poll_interval, or `wait_command_done()`), then the step's tool events,
// then the progress callback. Nobody starts step k+1 before all finished k.
//
// Tool events (a GripperAction: suction_on = grasp, off = release). Suction:
// `set_digital_out(suction_pin,1|0)`. Parallel gripper (the Pro 630 adaptive gripper, reference §1.6;
// ElephantArmOptions::tool): a grasp closes it, a release opens it, and a round whose first event on that arm
// is a grasp first opens it (before the descent) unless it is known to be open already. In kToolIo mode close
// = `set_digital_out(17,0)` `set_digital_out(16,1)`, open = `set_digital_out(16,0)` `set_digital_out(17,1)`
// (never both pins on), and after the settle time the driven pin goes back to 0 (the reference's "return both
// to 0 afterwards"); in kRs485 mode `set_gripper_state(1|0,speed_percent)`. The adaptive gripper reports no
// state over port 5001, so the driver waits ParallelGripperOptions::settle (the documented open/close time)
// before the arm moves again; arms acting in the same step share one wait. Every gripper command gets the
// liveness reply deadline: a controller that does not answer it is a kFaulted result whose reason names the
// arm and the gripper command
// ("arm 'left': parallel gripper close: ...").
//
// Stopping: cancel or EmergencyStop makes the round send `task_stop()` to its arms and return kStopped. A
// stop is never queued behind a long wait: in kPollCheckRunning mode every request on the motion connection
// is short, and in kWaitCommandDone mode (which blocks the motion connection up to ~60 s) stops go over a
// second, dedicated connection per arm (`separate_stop_connection`, required in that mode). EmergencyStop
// talks to all controllers in parallel. A set_angles that crosses a concurrent stop is followed by another
// task_stop.
//
// Faults: a controller that refuses a command, reports the invalid sentinel, or stops short of a waypoint
// ends the round with that arm kFaulted (the others are stopped: kStopped) and an OK status. Liveness: in a
// round every request the controller answers at once (get_angles, set_angles, check_running, set_digital_out,
// task_stop) gets the short Pro630ClientOptions::liveness_timeout (300 ms) instead of command_timeout, so a
// controller that froze, dropped off the network or answers garbage is noticed within that deadline (plus one
// poll), the other arms get task_stop() at once, and the round again returns OK with that arm kFaulted
// ("controller not responding: ...") and the others kStopped — the per-arm result the orchestrator's fault
// continuation needs, never an RPC error. (kWaitCommandDone blocks in wait_command_done() for up to its own
// timeout, so liveness holds only in the default kPollCheckRunning mode.) Either way the arm is marked
// faulted (ArmStatus.faulted, fault_reason) and refuses motion until ResetFault, which re-runs the start-up
// check. GetArmStates never fails for one unreachable arm: that arm is reported faulted with its last known
// joints.
//
// Capture: one frame from the configured camera (services/arm_gateway/camera/, chosen by the cell file's
// camera.driver); its errors pass through (UNAVAILABLE naming the device for a missing or stale frame).
// Without a camera, FAILED_PRECONDITION carrying the reason (e.g. the cell file names no camera.driver).
//
// Units and frames: SI, world frame (see arm_backend.h); degrees/mm exist only inside Pro630Client.
//
// Thread-safety: all methods are thread-safe. One ExecuteRound at a time (a second gets FAILED_PRECONDITION).
//
// Status codes: Create returns INVALID_ARGUMENT for bad options (naming the field) and, with
// require_all_arms, the start-up error of the first arm that failed (UNAVAILABLE, DEADLINE_EXCEEDED,
// FAILED_PRECONDITION). ExecuteRound: NOT_FOUND (unknown arm), INVALID_ARGUMENT (duplicate arm, bad
// trajectory, outside joint limits), FAILED_PRECONDITION (e-stopped, faulted, busy, trajectory not starting
// at the current joints, a controller refusing get_angles at the start); a transport failure is a kFaulted
// arm result, not a status. ResetFault: NOT_FOUND for an unknown arm, FAILED_PRECONDITION when the start-up
// check still fails or a round is executing.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_ELEPHANT_BACKEND_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_ELEPHANT_BACKEND_H_

#include <Eigen/Geometry>
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "services/arm_gateway/arm_backend.h"
#include "services/arm_gateway/backends/elephant/pro630_client.h"
#include "services/arm_gateway/backends/elephant/round_timeline.h"
#include "services/arm_gateway/camera/camera.h"

namespace exs2d::arm_gateway::elephant {

// Tool frame pose in the arm BASE frame for joint angles (rad). Must be thread-safe.
using ToolPoseFn = std::function<Eigen::Isometry3d(const Eigen::VectorXd& joints_rad)>;

enum class ArmTool { kSuction, kParallelGripper };

// How the controller drives the adaptive gripper (reference §1.6); must match the mode the gripper was put
// in.
enum class GripperDrive {
  kToolIo,  // tool outputs 16 (close) and 17 (open)
  kRs485,   // set_gripper_state over the tool RS-485
};

inline constexpr int kGripperClosePin = 16;  // Tool OUT1.
inline constexpr int kGripperOpenPin = 17;   // Tool OUT2.

struct ParallelGripperOptions {
  GripperDrive drive = GripperDrive::kToolIo;
  absl::Duration settle = absl::Seconds(1);  // Time to open or close fully, (0, 10 s].
  int speed_percent = 50;                    // kRs485: set_gripper_state speed, 1..100.
};

struct ElephantArmOptions {
  std::string name;                      // Unique, non-empty ("left").
  std::vector<std::string> joint_names;  // 6 names; empty = "joint1".."joint6".
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  // Refused before anything is sent (the gateway's safety layer checks first; this is defence in depth).
  // Empty = the Pro 630 soft limits J1 ±180, J2 -270..90, J3 ±150, J4 -260..80, J5 ±168, J6 ±174 deg.
  Eigen::VectorXd lower_limits_rad;
  Eigen::VectorXd upper_limits_rad;
  ToolPoseFn tool_pose_in_base;  // Optional FK; without it get_coords() is used.
  Eigen::Isometry3d tool_in_flange = Eigen::Isometry3d::Identity();  // Only with get_coords().
  Pro630ClientOptions controller;                                    // host, port, timeouts.
  int suction_pin = 0;  // set_digital_out pin of the suction valve, 0..63 (0..5 = base OUT1..6).
  ArmTool tool = ArmTool::kSuction;
  ParallelGripperOptions gripper;  // Only with kParallelGripper.
};

enum class MotionCompletion {
  kPollCheckRunning,  // check_running() every poll_interval (default; one connection is enough).
  kWaitCommandDone,   // wait_command_done(); needs separate_stop_connection.
};

struct ElephantBackendOptions {
  std::vector<ElephantArmOptions> arms;  // Cell config order.
  MotionCompletion completion = MotionCompletion::kPollCheckRunning;
  // A second TCP connection per arm used only for task_stop().
  bool separate_stop_connection = false;
  absl::Duration poll_interval = absl::Milliseconds(20);
  SpeedMapping speed;
  // An arm is at a waypoint when idle and every joint is within this of the target (ArmCtl uses 3 deg).
  double arrival_tolerance_rad = 2.0 * M_PI / 180.0;
  // The first waypoint must be this close to the measured joints.
  double start_tolerance_rad = 2.0 * M_PI / 180.0;
  // Idle but not yet at the target (the controller may report idle just before a queued move starts):
  // keep waiting this long before declaring the arm stuck.
  absl::Duration arrival_grace = absl::Seconds(1);
  // A step may take factor * expected controller time + margin before DEADLINE_EXCEEDED.
  double motion_timeout_factor = 2.0;
  absl::Duration motion_timeout_margin = absl::Seconds(5);
  bool start_arms_on_create = true;
  // Create fails when an arm cannot be started; otherwise that arm starts faulted.
  bool require_all_arms = true;
  // The cell camera (Capture). Null: Capture is FAILED_PRECONDITION with `no_camera_reason`.
  std::shared_ptr<camera::Camera> camera;
  std::string no_camera_reason = "no camera configured for this cell";
};

class ElephantBackend final : public ArmBackend {
 public:
  static absl::StatusOr<std::unique_ptr<ElephantBackend>> Create(const ElephantBackendOptions& options);
  ~ElephantBackend() override;

  absl::string_view backend_name() const override { return "elephant"; }
  absl::StatusOr<std::vector<ArmStatus>> GetArmStates() override;
  absl::StatusOr<CapturedFrame> Capture() override;
  absl::StatusOr<RoundResult> ExecuteRound(const RoundCommand& command, const std::atomic<bool>& cancel,
                                           const ProgressCallback& progress) override;
  absl::Status EmergencyStop(absl::string_view reason) override;
  absl::Status ResetFault(absl::string_view arm) override;

 private:
  struct Arm;
  struct StepFailure;

  explicit ElephantBackend(const ElephantBackendOptions& options);

  absl::StatusOr<int> ArmIndex(absl::string_view name) const;
  absl::Status StartArm(Arm& arm);
  // Reads joints (and the tool pose) into the cached state; marks the arm faulted on error.
  absl::Status RefreshArm(Arm& arm, bool with_tool_pose, ReplyDeadline deadline = ReplyDeadline::kCommand);
  void MarkFaulted(Arm& arm, const absl::Status& cause);
  ArmStatus Snapshot(const Arm& arm) const;
  std::vector<ArmStatus> SnapshotAll() const;
  Pro630Client& StopClient(Arm& arm);
  // task_stop() on the given arms in parallel; returns the first error.
  absl::Status StopArms(const std::vector<int>& arm_indices, ReplyDeadline deadline = ReplyDeadline::kCommand);
  bool StopRequested(const std::atomic<bool>& cancel) const;
  // Sleeps up to `duration`, waking early on a stop request.
  void WaitForStopOr(absl::Duration duration);
  // One tool event per listed arm (command index, grasp?), all in parallel: sends each arm's command, waits
  // the longest gripper settle time once, then returns the driven IO pins to 0. Updates the cached gripper
  // state. On an error sets *failed_arm to the command index and returns the error, naming the arm.
  absl::Status ToolEvents(const std::vector<int>& indices, const std::vector<std::pair<size_t, bool>>& events,
                          size_t* failed_arm);

  const ElephantBackendOptions options_;
  std::vector<std::unique_ptr<Arm>> arms_;

  std::atomic<bool> round_active_{false};
  std::atomic<bool> stop_requested_{false};
  mutable absl::Mutex wake_mu_;
  absl::CondVar wake_cv_;

  mutable absl::Mutex state_mu_;  // Guards every Arm's cached state.
};

}  // namespace exs2d::arm_gateway::elephant

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_ELEPHANT_BACKEND_H_
