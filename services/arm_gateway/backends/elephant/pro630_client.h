// Client for one Pro 630 controller connection (TCP text protocol, port 5001). One instance = one TCP
// connection; the ElephantBackend opens one per arm for motion and, optionally, a second one for stops.
//
// Protocol handling (reference §1, §4):
//   - request `name(args)\n`, numbers with at most 3 decimals; reply `name:value` without terminator, read
//   with
//     Pro630ReplyReader (resync on `name:`, lists end at `]`, free text ends after a quiet period);
//   - exactly one request outstanding per connection (a mutex held for the whole exchange), as pymycobot
//   does;
//   - per-command timeouts: `power_on` ~30 s, `state_on` ~30 s, `wait_command_done` ~60 s, others ~10 s; the
//     commands a controller answers at once (state_check, get_angles, get_coords, set_angles, check_running,
//     task_stop, set_digital_out, set_gripper_state) can instead be given the short `liveness_timeout`
//     (ReplyDeadline::kLiveness), so a controller that stopped answering is noticed in a few hundred ms (the
//     backend does so in rounds); a reconnect is then bounded by it too;
//   - bytes already waiting on the socket before a request are stale and dropped; after a timeout the
//     connection is closed (a late reply would otherwise be mistaken for the next one) and reopened lazily;
//   - a broken connection (connect/send failure, EOF before the reply) is reopened and the request re-sent
//     once: every command this client sends is absolute (targets, pin levels, stop), so a repeat is harmless.
//
// Units: the public API is SI (radians, meters); degrees and millimetres exist only on the wire.
//
// Thread-safety: every method is thread-safe; concurrent calls are serialized (one request at a time), so a
// call can wait behind the one in flight, at most for that command's timeout.
//
// Status codes: INVALID_ARGUMENT for bad options or arguments (naming the field); UNAVAILABLE when the
// controller cannot be reached or the connection breaks twice; DEADLINE_EXCEEDED when no complete reply comes
// in time; FAILED_PRECONDITION for a `name:error...` reply, an unexpected value (`set_angles:[busy]`) or the
// invalid-angles sentinel; DATA_LOSS for a reply that has the right name but cannot be parsed.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_CLIENT_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_CLIENT_H_

#include <Eigen/Geometry>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "services/arm_gateway/backends/elephant/pro630_reply_reader.h"

namespace exs2d::arm_gateway::elephant {

struct Pro630ClientOptions {
  std::string host;  // IPv4 address or host name; non-empty.
  int port = 5001;   // 1..65535.
  absl::Duration connect_timeout = absl::Seconds(3);
  absl::Duration command_timeout = absl::Seconds(10);
  absl::Duration power_on_timeout = absl::Seconds(30);
  absl::Duration state_on_timeout = absl::Seconds(30);
  absl::Duration wait_command_done_timeout = absl::Seconds(60);
  // Reply deadline of an immediately answered command sent with ReplyDeadline::kLiveness (<= command_timeout).
  absl::Duration liveness_timeout = absl::Milliseconds(300);
  // How long a free-text reply (an error message: no end marker) must be followed by silence to be complete.
  absl::Duration text_reply_quiet_period = absl::Milliseconds(20);
};

// Which reply deadline a command gets: the long command_timeout, or the short liveness_timeout.
enum class ReplyDeadline { kCommand, kLiveness };

class Pro630Client final {
 public:
  // Validates the options; does not connect (the first request does).
  static absl::StatusOr<std::unique_ptr<Pro630Client>> Create(const Pro630ClientOptions& options);
  ~Pro630Client();

  Pro630Client(const Pro630Client&) = delete;
  Pro630Client& operator=(const Pro630Client&) = delete;

  // `power_on()` -> `power_on:[ok]`.
  absl::Status PowerOn();
  // `state_on()` -> `state_on:[ok]` (enables motion; needs power).
  absl::Status StateOn();
  // `state_check()` -> true for `state_check:1` (enabled).
  absl::StatusOr<bool> StateCheck(ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `get_angles()`: six joint angles in radians.
  absl::StatusOr<Eigen::VectorXd> GetAngles(ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `get_coords()`: flange pose in the arm base frame (SI).
  absl::StatusOr<Eigen::Isometry3d> GetCoords(ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `set_angles(j1,...,j6,speed)`: six finite joint angles in radians, speed 1..2000. Returns on `[ok]`
  // (the controller queues the move and answers at once).
  absl::Status SetAngles(const Eigen::VectorXd& joints_rad, int speed,
                         ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `check_running()` -> true while moving.
  absl::StatusOr<bool> CheckRunning(ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `wait_command_done()`: blocks until the controller reports its motion done (`wait_command_done:0`).
  absl::Status WaitCommandDone();
  // `task_stop()` -> `task_stop:[ok]`.
  absl::Status TaskStop(ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `set_free_move(1|0)` -> `set_free_move:[ok]`: free-drive (the arm can be guided by hand) on or off.
  absl::Status SetFreeMove(bool on);
  // `set_digital_out(pin,0|1)`, pin 0..63.
  absl::Status SetDigitalOut(int pin, bool on, ReplyDeadline deadline = ReplyDeadline::kCommand);
  // `set_gripper_state(0|1,speed)`: the adaptive gripper in 485 mode (reference §1.6), 1 = close, 0 = open,
  // speed 1..100. The reference gives no reply text; like every other set_* command it is taken to answer
  // `set_gripper_state:[ok]` at once (anything else is FAILED_PRECONDITION).
  absl::Status SetGripperState(bool close, int speed, ReplyDeadline deadline = ReplyDeadline::kCommand);

  // Sends `name(args)\n` and returns the reply value (text after `name:`), or the error of the exchange.
  // A value starting with "error" becomes FAILED_PRECONDITION.
  absl::StatusOr<std::string> Call(absl::string_view name, const std::vector<std::string>& args,
                                   ReplyShape shape, absl::Duration timeout);

  // Closes the connection (the next request reconnects).
  void Disconnect();

  const Pro630ClientOptions& options() const { return options_; }
  // Number of successful TCP connects so far (reconnect diagnostics and tests).
  int connections_opened() const { return connections_opened_.load(); }
  std::string endpoint() const;

 private:
  explicit Pro630Client(const Pro630ClientOptions& options) : options_(options) {}

  // Connect bounded by min(connect_timeout, `limit`).
  absl::Status EnsureConnectedLocked(absl::Duration limit) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Duration Timeout(ReplyDeadline deadline) const;
  void CloseLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Drops bytes already waiting on the socket; returns false when the peer closed the connection.
  bool DrainStaleLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // One send + read. `retryable` is set when the connection broke before any reply byte arrived.
  absl::StatusOr<std::string> ExchangeLocked(absl::string_view name, const std::string& request,
                                             ReplyShape shape, absl::Duration timeout, bool* retryable)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status ExpectOk(absl::string_view name, absl::Duration timeout);
  absl::StatusOr<bool> ExpectFlag(absl::string_view name, absl::Duration timeout);

  const Pro630ClientOptions options_;
  absl::Mutex mu_;
  int fd_ ABSL_GUARDED_BY(mu_) = -1;
  std::atomic<int> connections_opened_{0};
};

}  // namespace exs2d::arm_gateway::elephant

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_CLIENT_H_
