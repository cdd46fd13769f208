#include "services/arm_gateway/backends/elephant/pro630_client.h"

#include <algorithm>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "services/arm_gateway/backends/elephant/pro630_wire.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway::elephant {
namespace {

int RemainingMs(absl::Time deadline) {
  const absl::Duration left = deadline - absl::Now();
  if (left <= absl::ZeroDuration()) return 0;
  return static_cast<int>(
      std::min<int64_t>(absl::ToInt64Milliseconds(absl::Ceil(left, absl::Milliseconds(1))), 1 << 30));
}

// Waits until fd is readable (or writable) or the deadline passes. Returns >0 ready, 0 timeout, <0 error.
int PollFd(int fd, short events, absl::Time deadline) {
  for (;;) {
    pollfd pfd{fd, events, 0};
    const int rc = ::poll(&pfd, 1, RemainingMs(deadline));
    if (rc < 0 && errno == EINTR) continue;
    return rc;
  }
}

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

absl::StatusOr<std::unique_ptr<Pro630Client>> Pro630Client::Create(const Pro630ClientOptions& options) {
  if (options.host.empty()) return absl::InvalidArgumentError("host: must not be empty");
  if (options.port < 1 || options.port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("port: ", options.port, " is outside 1..65535"));
  }
  const std::pair<const char*, absl::Duration> timeouts[] = {
      {"connect_timeout", options.connect_timeout},
      {"command_timeout", options.command_timeout},
      {"power_on_timeout", options.power_on_timeout},
      {"state_on_timeout", options.state_on_timeout},
      {"wait_command_done_timeout", options.wait_command_done_timeout},
      {"text_reply_quiet_period", options.text_reply_quiet_period},
      {"liveness_timeout", options.liveness_timeout},
  };
  for (const auto& [name, value] : timeouts) {
    if (value <= absl::ZeroDuration() || value == absl::InfiniteDuration()) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": must be positive and finite"));
    }
  }
  return std::unique_ptr<Pro630Client>(new Pro630Client(options));
}

Pro630Client::~Pro630Client() {
  absl::MutexLock lock(&mu_);
  CloseLocked();
}

std::string Pro630Client::endpoint() const { return absl::StrCat(options_.host, ":", options_.port); }

void Pro630Client::Disconnect() {
  absl::MutexLock lock(&mu_);
  CloseLocked();
}

void Pro630Client::CloseLocked() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

absl::Duration Pro630Client::Timeout(ReplyDeadline deadline) const {
  return deadline == ReplyDeadline::kLiveness ? std::min(options_.liveness_timeout, options_.command_timeout)
                                              : options_.command_timeout;
}

absl::Status Pro630Client::EnsureConnectedLocked(absl::Duration limit) {
  if (fd_ >= 0) return absl::OkStatus();
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* resolved = nullptr;
  const std::string port_text = absl::StrCat(options_.port);
  const int gai = ::getaddrinfo(options_.host.c_str(), port_text.c_str(), &hints, &resolved);
  if (gai != 0 || resolved == nullptr) {
    return absl::UnavailableError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": cannot resolve host: ", ::gai_strerror(gai)));
  }
  sockaddr_in address{};
  std::memcpy(&address, resolved->ai_addr, sizeof(address));
  ::freeaddrinfo(resolved);

  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return absl::UnavailableError(absl::StrCat("socket(): ", ErrnoText()));
  // Non-blocking for the whole lifetime: every wait goes through poll() with a deadline.
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  const absl::Duration connect_timeout = std::min(options_.connect_timeout, limit);
  const absl::Time deadline = absl::Now() + connect_timeout;
  int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  if (rc < 0 && errno != EINPROGRESS) {
    const std::string reason = ErrnoText();
    ::close(fd);
    return absl::UnavailableError(absl::StrCat("Pro 630 controller ", endpoint(), ": connect: ", reason));
  }
  if (rc < 0) {
    rc = PollFd(fd, POLLOUT, deadline);
    if (rc <= 0) {
      ::close(fd);
      return absl::UnavailableError(absl::StrCat("Pro 630 controller ", endpoint(),
                                                 ": connect timed out after ",
                                                 absl::FormatDuration(connect_timeout)));
    }
    int error = 0;
    socklen_t length = sizeof(error);
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
    if (error != 0) {
      ::close(fd);
      return absl::UnavailableError(
          absl::StrCat("Pro 630 controller ", endpoint(), ": connect: ", std::strerror(error)));
    }
  }
  fd_ = fd;
  connections_opened_.fetch_add(1);
  return absl::OkStatus();
}

bool Pro630Client::DrainStaleLocked() {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n > 0) {
      spdlog::debug("Pro 630 {}: dropped {} stale bytes", endpoint(), n);
      continue;
    }
    if (n == 0) return false;
    if (errno == EINTR) continue;
    return errno == EAGAIN || errno == EWOULDBLOCK;
  }
}

absl::StatusOr<std::string> Pro630Client::ExchangeLocked(absl::string_view name, const std::string& request,
                                                         ReplyShape shape, absl::Duration timeout,
                                                         bool* retryable) {
  *retryable = false;
  const absl::Time deadline = absl::Now() + timeout;
  if (!DrainStaleLocked()) {
    CloseLocked();
    *retryable = true;
    return absl::UnavailableError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": connection closed by peer"));
  }
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd_, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (PollFd(fd_, POLLOUT, deadline) > 0) continue;
      CloseLocked();
      return absl::DeadlineExceededError(
          absl::StrCat("Pro 630 controller ", endpoint(), ": sending ", name, " timed out"));
    }
    const std::string reason = ErrnoText();
    CloseLocked();
    *retryable = true;
    return absl::UnavailableError(absl::StrCat("Pro 630 controller ", endpoint(), ": send: ", reason));
  }

  Pro630ReplyReader reader(name, shape);
  char buffer[4096];
  for (;;) {
    absl::Time wait_until = deadline;
    if (reader.state() == Pro630ReplyReader::State::kNeedsQuiet) {
      wait_until = std::min(deadline, absl::Now() + options_.text_reply_quiet_period);
    }
    const int ready = PollFd(fd_, POLLIN, wait_until);
    if (ready == 0) {
      if (reader.state() == Pro630ReplyReader::State::kNeedsQuiet) return reader.value();
      CloseLocked();
      return absl::DeadlineExceededError(
          absl::StrCat("Pro 630 controller ", endpoint(), ": no complete reply to ", name, "() within ",
                       absl::FormatDuration(timeout), reader.synced() ? " (partial reply)" : ""));
    }
    const ssize_t n = ready > 0 ? ::recv(fd_, buffer, sizeof(buffer), 0) : -1;
    if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n <= 0) {
      const std::string reason = n == 0 ? "connection closed by peer" : ErrnoText();
      if (reader.state() == Pro630ReplyReader::State::kNeedsQuiet) {
        CloseLocked();
        return reader.value();
      }
      CloseLocked();
      *retryable = !reader.synced();
      return absl::UnavailableError(
          absl::StrCat("Pro 630 controller ", endpoint(), ": ", reason, " while waiting for ", name));
    }
    if (reader.Append(absl::string_view(buffer, static_cast<size_t>(n))) ==
        Pro630ReplyReader::State::kComplete) {
      if (reader.discarded_bytes() > 0) {
        spdlog::warn("Pro 630 {}: resynced on '{}:', skipped {} stale or garbled bytes", endpoint(),
                     std::string(name), reader.discarded_bytes());
      }
      return reader.value();
    }
  }
}

absl::StatusOr<std::string> Pro630Client::Call(absl::string_view name, const std::vector<std::string>& args,
                                               ReplyShape shape, absl::Duration timeout) {
  const std::string request = FormatRequest(name, args);
  absl::MutexLock lock(&mu_);
  absl::StatusOr<std::string> value;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (absl::Status connected = EnsureConnectedLocked(timeout); !connected.ok()) {
      value = connected;
      continue;
    }
    bool retryable = false;
    value = ExchangeLocked(name, request, shape, timeout, &retryable);
    if (value.ok() || !retryable) break;
    spdlog::warn("Pro 630 {}: {}; reconnecting and re-sending {}()", endpoint(),
                 std::string(value.status().message()), std::string(name));
  }
  if (!value.ok()) return value.status();
  if (absl::StartsWithIgnoreCase(*value, "error")) {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), " refused ", name, "(): ", *value));
  }
  return value;
}

absl::Status Pro630Client::ExpectOk(absl::string_view name, absl::Duration timeout) {
  absl::StatusOr<std::string> value = Call(name, {}, ReplyShape::kBracketed, timeout);
  if (!value.ok()) return value.status();
  if (*value != "[ok]") {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": ", name, "() answered '", *value, "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<bool> Pro630Client::ExpectFlag(absl::string_view name, absl::Duration timeout) {
  absl::StatusOr<std::string> value = Call(name, {}, ReplyShape::kFlag, timeout);
  if (!value.ok()) return value.status();
  if (*value == "1") return true;
  if (*value == "0") return false;
  return absl::FailedPreconditionError(
      absl::StrCat("Pro 630 controller ", endpoint(), ": ", name, "() answered '", *value, "'"));
}

absl::Status Pro630Client::PowerOn() { return ExpectOk("power_on", options_.power_on_timeout); }
absl::Status Pro630Client::StateOn() { return ExpectOk("state_on", options_.state_on_timeout); }
absl::StatusOr<bool> Pro630Client::StateCheck(ReplyDeadline deadline) {
  return ExpectFlag("state_check", Timeout(deadline));
}
absl::StatusOr<bool> Pro630Client::CheckRunning(ReplyDeadline deadline) {
  return ExpectFlag("check_running", Timeout(deadline));
}
absl::Status Pro630Client::TaskStop(ReplyDeadline deadline) { return ExpectOk("task_stop", Timeout(deadline)); }

absl::Status Pro630Client::WaitCommandDone() {
  absl::StatusOr<bool> running = ExpectFlag("wait_command_done", options_.wait_command_done_timeout);
  if (!running.ok()) return running.status();
  if (*running) {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": wait_command_done() answered 1"));
  }
  return absl::OkStatus();
}

namespace {

absl::StatusOr<WireList6> ParseListReply(const std::string& endpoint, absl::string_view name,
                                         const std::string& value) {
  absl::StatusOr<WireList6> numbers = ParseList6(value);
  if (!numbers.ok()) {
    return absl::DataLossError(absl::StrCat("Pro 630 controller ", endpoint, ": bad ", name,
                                            " reply: ", numbers.status().message()));
  }
  if (IsInvalidSentinel(*numbers)) {
    return absl::FailedPreconditionError(absl::StrCat("Pro 630 controller ", endpoint, ": ", name,
                                                      "() returned the invalid sentinel ", value));
  }
  return numbers;
}

}  // namespace

absl::StatusOr<Eigen::VectorXd> Pro630Client::GetAngles(ReplyDeadline deadline) {
  absl::StatusOr<std::string> value = Call("get_angles", {}, ReplyShape::kBracketed, Timeout(deadline));
  if (!value.ok()) return value.status();
  absl::StatusOr<WireList6> degrees = ParseListReply(endpoint(), "get_angles", *value);
  if (!degrees.ok()) return degrees.status();
  Eigen::VectorXd radians(kPro630JointCount);
  for (int i = 0; i < kPro630JointCount; ++i) radians[i] = DegreesToRadians((*degrees)[i]);
  return radians;
}

absl::StatusOr<Eigen::Isometry3d> Pro630Client::GetCoords(ReplyDeadline deadline) {
  absl::StatusOr<std::string> value = Call("get_coords", {}, ReplyShape::kBracketed, Timeout(deadline));
  if (!value.ok()) return value.status();
  absl::StatusOr<WireList6> coords = ParseListReply(endpoint(), "get_coords", *value);
  if (!coords.ok()) return coords.status();
  return WireCoordsToPose(*coords);
}

absl::Status Pro630Client::SetAngles(const Eigen::VectorXd& joints_rad, int speed, ReplyDeadline deadline) {
  if (joints_rad.size() != kPro630JointCount) {
    return absl::InvalidArgumentError(
        absl::StrCat("joints_rad: expected ", kPro630JointCount, " values, got ", joints_rad.size()));
  }
  if (speed < 1 || speed > kPro630MaxSpeedArg) {
    return absl::InvalidArgumentError(absl::StrCat("speed: ", speed, " is outside 1..", kPro630MaxSpeedArg));
  }
  std::vector<std::string> args;
  for (int i = 0; i < kPro630JointCount; ++i) {
    if (!std::isfinite(joints_rad[i])) {
      return absl::InvalidArgumentError(absl::StrCat("joints_rad[", i, "]: not finite"));
    }
    args.push_back(FormatRequestNumber(RadiansToDegrees(joints_rad[i])));
  }
  args.push_back(absl::StrCat(speed));
  absl::StatusOr<std::string> value =
      Call("set_angles", args, ReplyShape::kBracketed, Timeout(deadline));
  if (!value.ok()) return value.status();
  if (*value != "[ok]") {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": set_angles() answered '", *value, "'"));
  }
  return absl::OkStatus();
}

absl::Status Pro630Client::SetFreeMove(bool on) {
  absl::StatusOr<std::string> value =
      Call("set_free_move", {on ? "1" : "0"}, ReplyShape::kBracketed, options_.command_timeout);
  if (!value.ok()) return value.status();
  if (*value != "[ok]") {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": set_free_move() answered '", *value, "'"));
  }
  return absl::OkStatus();
}

absl::Status Pro630Client::SetDigitalOut(int pin, bool on, ReplyDeadline deadline) {
  if (pin < 0 || pin > 63) return absl::InvalidArgumentError(absl::StrCat("pin: ", pin, " is outside 0..63"));
  absl::StatusOr<std::string> value = Call("set_digital_out", {absl::StrCat(pin), on ? "1" : "0"},
                                           ReplyShape::kBracketed, Timeout(deadline));
  if (!value.ok()) return value.status();
  if (*value != "[ok]") {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": set_digital_out() answered '", *value, "'"));
  }
  return absl::OkStatus();
}

absl::Status Pro630Client::SetGripperState(bool close, int speed, ReplyDeadline deadline) {
  if (speed < 1 || speed > 100)
    return absl::InvalidArgumentError(absl::StrCat("speed: ", speed, " is outside 1..100"));
  absl::StatusOr<std::string> value = Call("set_gripper_state", {close ? "1" : "0", absl::StrCat(speed)},
                                           ReplyShape::kBracketed, Timeout(deadline));
  if (!value.ok()) return value.status();
  if (*value != "[ok]") {
    return absl::FailedPreconditionError(
        absl::StrCat("Pro 630 controller ", endpoint(), ": set_gripper_state() answered '", *value, "'"));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::arm_gateway::elephant
