// A fake Elephant Robotics Pro 630 controller for tests: a TCP server on 127.0.0.1 (port 0 = any free port)
// speaking the port-5001 text protocol as the reference describes it (§1): requests `name(args)` with or
// without a trailing newline, replies `name:value` WITHOUT a terminator, optionally split into several TCP
// segments.
//
// Parsing: exact command names, exact argument counts, numeric arguments, joint soft limits in degrees
// (J1 ±180, J2 -270..90, J3 ±150, J4 -260..80, J5 ±168, J6 ±174), speed 1..2000 (0 is refused: the real
// controller would never finish the move), pins 0..63, levels 0/1. A bad request gets `name:error <reason>`;
// text that is not `name(...)` at all gets `error:malformed request`.
//
// Simulation: joints move linearly toward the target of set_angles, all joints arriving together (a LinuxCNC
// coordinated move), the largest joint at speed/2000 * full_speed_deg_per_s; moves received while moving are
// queued; check_running is 1 meanwhile; wait_command_done blocks until the queue is done (or task_stop);
// task_stop freezes the joints where they are and drops the queue. Power and enable state: power_on,
// state_on, state_off, power_off, start_robot; get_angles / get_coords return the invalid sentinel
// [-1.0, -2.0, -3.0, -4.0, -1.0, -1.0] while unpowered; set_angles is refused unless enabled.
// get_coords is the flange pose from the official modified-DH table (mm, deg; R = Rz*Ry*Rx).
//
// Adaptive gripper (reference §1.6), in the mode FakePro630Options::gripper_mode (the real one's is set once,
// with a power cycle): in IO mode tool outputs 16 = 1 and 17 = 0 close it, 16 = 0 and 17 = 1 open it (16 and
// 17 both on is counted as a pin conflict); in 485 mode `set_gripper_state(0|1,speed)` (state 0/1, speed an
// integer 1..100, reply `set_gripper_state:[ok]`, an assumption: the reference gives no reply text) opens or
// closes it, and in IO mode that command is refused (`set_gripper_state:error ...`). The jaws take
// gripper_travel_s (simulated) to travel; a set_angles received while they travel is counted
// (moves_during_gripper_travel), so a test can prove that the driver waited for the gripper.
//
// Recording: every request (exact text, connection id, receive time) and every motion (start, planned and
// actual end, stopped or not), so tests can assert the exact wire text and the ordering of events.
//
// Fault injection: one-shot faults for the next matching command (drop the connection, no reply, reply
// without its last byte, garbage before the reply, a replaced reply), and a lasting Responsiveness (a
// controller that froze, went off the network, or answers only garbage) until set back to kNormal.
//
// Thread-safety: all methods are thread-safe. One thread per connection plus an accept thread.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_TEST_FAKE_PRO630_CONTROLLER_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_TEST_FAKE_PRO630_CONTROLLER_H_

#include <array>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace exs2d::arm_gateway::elephant::testing {

using Joints6Deg = std::array<double, 6>;

enum class FakeGripperMode { kIo, kRs485 };
enum class GripperJaw { kUnknown, kOpening, kOpen, kClosing, kClosed };

struct FakePro630Options {
  Joints6Deg initial_angles_deg = {0.0, -90.0, 0.0, -90.0, 0.0, 0.0};  // Upright.
  bool powered = true;
  bool enabled = true;
  // Joint speed of the largest move at speed argument 2000 (the reference's ~108 deg/s feed cap).
  double full_speed_deg_per_s = 108.0;
  // Simulated seconds per wall second (> 0): makes long moves short in tests.
  double time_scale = 1.0;
  // 0: each reply in one write. Otherwise replies go out in chunks of this many bytes, `segment_gap` apart.
  int reply_segment_bytes = 0;
  absl::Duration segment_gap = absl::Milliseconds(1);
  FakeGripperMode gripper_mode = FakeGripperMode::kIo;  // The adaptive gripper's mode (reference §1.6).
  double gripper_travel_s = 0.5;                        // Full open <-> close travel, simulated seconds.
};

struct RecordedCommand {
  std::string text;    // Exactly as received, including a trailing "\n" when sent.
  std::string name;    // Parsed name ("" when malformed).
  int connection = 0;  // 1-based id of the accepting connection.
  absl::Time received;
};

struct RecordedMotion {
  Joints6Deg from_deg{};
  Joints6Deg to_deg{};
  int speed = 0;
  absl::Time received;  // When set_angles arrived.
  absl::Time start;     // When the move began (later than received when queued).
  absl::Time planned_end;
  absl::Time end;        // Planned end, or the task_stop time; InfiniteFuture while running.
  bool stopped = false;  // Ended by task_stop / power_off before reaching the target.
};

enum class FaultKind {
  kDropConnection,  // Close the connection instead of answering (the command is recorded, not executed).
  kNoReply,         // Execute, answer nothing.
  kTruncateReply,   // Execute, send the reply without its last byte.
  kGarbagePrefix,   // Execute, send `text` then the reply.
  kReplaceReply,    // Execute, send `text` instead of the reply.
};

// How the controller answers from now on (SetResponsiveness), for liveness tests.
enum class Responsiveness {
  kNormal,
  kFrozen,        // Requests are received and recorded but neither executed nor answered (a hung controller).
  kDisconnected,  // Open connections are closed; new ones are accepted and closed at once (cable pulled).
  kGarbage,       // Requests are executed; every reply is replaced by bytes that are no valid reply.
};

struct InjectedFault {
  std::string command;  // Command name it applies to; "" = the next command whatever it is.
  FaultKind kind = FaultKind::kNoReply;
  std::string text;
};

class FakePro630Controller final {
 public:
  // Binds 127.0.0.1:0 and starts serving.
  static absl::StatusOr<std::unique_ptr<FakePro630Controller>> Create(const FakePro630Options& options = {});
  ~FakePro630Controller();

  FakePro630Controller(const FakePro630Controller&) = delete;
  FakePro630Controller& operator=(const FakePro630Controller&) = delete;

  int port() const { return port_; }

  std::vector<RecordedCommand> commands() const;
  // Just the texts, with the trailing newline stripped (for readable assertions).
  std::vector<std::string> command_texts() const;
  std::vector<RecordedMotion> motions() const;
  int connections_accepted() const;
  void ClearRecords();

  void InjectFault(const InjectedFault& fault);
  // Closes every open client connection (the server keeps listening).
  void DropAllConnections();
  // Lasting until changed (see Responsiveness).
  void SetResponsiveness(Responsiveness mode);
  // Reply segmentation can change at run time.
  void SetReplySegmentBytes(int bytes);

  void SetPowered(bool powered);
  void SetEnabled(bool enabled);
  bool powered() const;
  bool enabled() const;
  bool digital_out(int pin) const;
  Joints6Deg angles_deg() const;
  bool running() const;

  // Free-drive (`set_free_move(1|0)`, reply `set_free_move:[ok]`; the reply text is an assumption, the reference
  // gives none): while on, set_angles is refused and a test can move the arm as a person guiding it would.
  // MoveByHand: FAILED_PRECONDITION unless free-drive is on; INVALID_ARGUMENT outside the joint limits.
  absl::Status MoveByHand(const Joints6Deg& angles_deg);
  bool free_move() const;

  // The adaptive gripper's jaws now; pin conflicts (16 and 17 on together) and set_angles received while the
  // jaws were travelling, since the start.
  GripperJaw gripper_jaw() const;
  int gripper_pin_conflicts() const;
  int moves_during_gripper_travel() const;

  // Blocks until at least `count` requests named `name` were received, or `timeout` passes (returns false).
  // Test synchronization without sleeps.
  bool WaitForCommand(absl::string_view name, int count, absl::Duration timeout) const;

  // Flange pose [x, y, z (mm), rx, ry, rz (deg)] from the official modified-DH table.
  static Joints6Deg ForwardKinematicsMmDeg(const Joints6Deg& joints_deg);

 private:
  struct Motion {
    Joints6Deg from{};
    Joints6Deg to{};
    int speed = 0;
    absl::Time start;
    absl::Duration duration;
    size_t record = 0;
  };
  struct Connection {
    int fd = -1;
    int id = 0;
    std::thread thread;
  };

  explicit FakePro630Controller(const FakePro630Options& options) : options_(options) {}

  void AcceptLoop();
  void ServeConnection(int fd, int id);
  // Returns the reply text, or nullopt to close the connection.
  std::string Execute(const std::string& name, const std::vector<std::string>& args, bool parsed,
                      absl::string_view text);
  void AdvanceLocked(absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  Joints6Deg CurrentAnglesLocked(absl::Time now) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  void StopMotionLocked(absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Duration MoveDuration(const Joints6Deg& from, const Joints6Deg& to, int speed) const;
  GripperJaw JawLocked(absl::Time now) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Starts the jaws toward closed / open (no-op when already there or on the way).
  void DriveJawLocked(bool close, absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void SendReply(int fd, const std::string& reply);

  const FakePro630Options options_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::thread accept_thread_;

  mutable absl::Mutex mu_;
  bool shutting_down_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::unique_ptr<Connection>> connections_ ABSL_GUARDED_BY(mu_);
  int next_connection_id_ ABSL_GUARDED_BY(mu_) = 1;
  std::vector<RecordedCommand> commands_ ABSL_GUARDED_BY(mu_);
  std::vector<RecordedMotion> motions_ ABSL_GUARDED_BY(mu_);
  std::deque<InjectedFault> faults_ ABSL_GUARDED_BY(mu_);
  int reply_segment_bytes_ ABSL_GUARDED_BY(mu_) = 0;
  Responsiveness responsiveness_ ABSL_GUARDED_BY(mu_) = Responsiveness::kNormal;
  bool free_move_ ABSL_GUARDED_BY(mu_) = false;
  bool powered_ ABSL_GUARDED_BY(mu_) = true;
  bool enabled_ ABSL_GUARDED_BY(mu_) = true;
  Joints6Deg angles_ ABSL_GUARDED_BY(mu_){};
  std::optional<Motion> active_ ABSL_GUARDED_BY(mu_);
  std::deque<Motion> queued_ ABSL_GUARDED_BY(mu_);
  std::map<int, bool> digital_out_ ABSL_GUARDED_BY(mu_);
  // Jaw travel: toward closed (true) or open (false), arriving at jaw_arrival_; no target = never commanded.
  std::optional<bool> jaw_closing_ ABSL_GUARDED_BY(mu_);
  absl::Time jaw_arrival_ ABSL_GUARDED_BY(mu_) = absl::InfinitePast();
  int gripper_pin_conflicts_ ABSL_GUARDED_BY(mu_) = 0;
  int moves_during_gripper_travel_ ABSL_GUARDED_BY(mu_) = 0;
  absl::CondVar motion_changed_;
};

}  // namespace exs2d::arm_gateway::elephant::testing

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_TEST_FAKE_PRO630_CONTROLLER_H_
