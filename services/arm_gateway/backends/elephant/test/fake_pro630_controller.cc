#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace exs2d::arm_gateway::elephant::testing {
namespace {

constexpr double kLowerDeg[6] = {-180.0, -270.0, -150.0, -260.0, -168.0, -174.0};
constexpr double kUpperDeg[6] = {180.0, 90.0, 150.0, 80.0, 168.0, 174.0};
constexpr char kSentinel[] = "[-1.0, -2.0, -3.0, -4.0, -1.0, -1.0]";

// Like Python's repr of a float with 6 decimals at most: "0.174058", "-90.0".
std::string FormatReplyNumber(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  std::string text(buffer);
  size_t last = text.find_last_not_of('0');
  if (text[last] == '.') ++last;
  text.erase(last + 1);
  if (text == "-0.0") text = "0.0";
  return text;
}

std::string FormatList(const Joints6Deg& values) {
  std::vector<std::string> parts;
  for (double v : values) parts.push_back(FormatReplyNumber(v));
  return absl::StrCat("[", absl::StrJoin(parts, ", "), "]");
}

int ArgCount(absl::string_view name) {
  static const std::pair<const char*, int> kCommands[] = {
      {"power_on", 0},          {"power_off", 0},       {"is_power_on", 0},     {"state_on", 0},
      {"state_off", 0},         {"state_check", 0},     {"start_robot", 0},     {"get_angles", 0},
      {"get_coords", 0},        {"set_angles", 7},      {"check_running", 0},   {"wait_command_done", 0},
      {"task_stop", 0},         {"set_digital_out", 2}, {"get_digital_out", 1}, {"set_free_move", 1},
      {"set_gripper_state", 2},
  };
  for (const auto& [command, count] : kCommands) {
    if (name == command) return count;
  }
  return -1;
}

// Splits `name(a,b)` into name and arguments; false when the text is not of that shape.
bool ParseRequest(absl::string_view text, std::string* name, std::vector<std::string>* args) {
  text = absl::StripAsciiWhitespace(text);
  const size_t open = text.find('(');
  if (open == absl::string_view::npos || open == 0 || text.back() != ')') return false;
  const absl::string_view head = text.substr(0, open);
  for (char c : head) {
    if (!(absl::ascii_islower(c) || absl::ascii_isdigit(c) || c == '_')) return false;
  }
  *name = std::string(head);
  const absl::string_view inner = absl::StripAsciiWhitespace(text.substr(open + 1, text.size() - open - 2));
  args->clear();
  if (inner.empty()) return true;
  for (absl::string_view part : absl::StrSplit(inner, ',')) {
    args->push_back(std::string(absl::StripAsciiWhitespace(part)));
  }
  return true;
}

Eigen::Matrix4d MdhLink(double alpha_deg, double a_mm, double d_mm, double theta_deg) {
  const double alpha = alpha_deg * M_PI / 180.0;
  const double theta = theta_deg * M_PI / 180.0;
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  t.translate(Eigen::Vector3d(a_mm, 0.0, 0.0));
  t.translate(Eigen::Vector3d(0.0, 0.0, d_mm));
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  return t.matrix();
}

}  // namespace

absl::StatusOr<std::unique_ptr<FakePro630Controller>> FakePro630Controller::Create(
    const FakePro630Options& options) {
  if (!(options.time_scale > 0.0) || !(options.full_speed_deg_per_s > 0.0)) {
    return absl::InvalidArgumentError("time_scale and full_speed_deg_per_s must be positive");
  }
  std::unique_ptr<FakePro630Controller> controller(new FakePro630Controller(options));
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return absl::InternalError(absl::StrCat("socket: ", std::strerror(errno)));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 || ::listen(fd, 16) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    return absl::InternalError(absl::StrCat("bind/listen: ", reason));
  }
  socklen_t length = sizeof(address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  controller->listen_fd_ = fd;
  controller->port_ = ntohs(address.sin_port);
  {
    absl::MutexLock lock(&controller->mu_);
    controller->powered_ = options.powered;
    controller->enabled_ = options.enabled && options.powered;
    controller->angles_ = options.initial_angles_deg;
    controller->reply_segment_bytes_ = options.reply_segment_bytes;
  }
  controller->accept_thread_ = std::thread([c = controller.get()] { c->AcceptLoop(); });
  return controller;
}

FakePro630Controller::~FakePro630Controller() {
  {
    absl::MutexLock lock(&mu_);
    shutting_down_ = true;
    for (auto& connection : connections_) {
      if (connection->fd >= 0) ::shutdown(connection->fd, SHUT_RDWR);
    }
    motion_changed_.SignalAll();
  }
  ::shutdown(listen_fd_, SHUT_RDWR);
  if (accept_thread_.joinable()) accept_thread_.join();
  ::close(listen_fd_);
  std::vector<std::unique_ptr<Connection>> connections;
  {
    absl::MutexLock lock(&mu_);
    connections.swap(connections_);
  }
  for (auto& connection : connections) {
    if (connection->thread.joinable()) connection->thread.join();
  }
}

void FakePro630Controller::AcceptLoop() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    absl::MutexLock lock(&mu_);
    if (shutting_down_) {
      if (fd >= 0) ::close(fd);
      return;
    }
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      return;
    }
    if (responsiveness_ == Responsiveness::kDisconnected) {
      ::close(fd);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    auto connection = std::make_unique<Connection>();
    connection->fd = fd;
    connection->id = next_connection_id_++;
    Connection* raw = connection.get();
    connections_.push_back(std::move(connection));
    raw->thread = std::thread([this, fd, id = raw->id] { ServeConnection(fd, id); });
  }
}

void FakePro630Controller::SendReply(int fd, const std::string& reply) {
  int segment = 0;
  {
    absl::MutexLock lock(&mu_);
    segment = reply_segment_bytes_;
  }
  if (segment <= 0) segment = static_cast<int>(reply.size());
  for (size_t offset = 0; offset < reply.size(); offset += static_cast<size_t>(segment)) {
    if (offset > 0) absl::SleepFor(options_.segment_gap);  // Forces separate TCP segments.
    const size_t n = std::min(reply.size() - offset, static_cast<size_t>(segment));
    if (::send(fd, reply.data() + offset, n, MSG_NOSIGNAL) < 0) return;
  }
}

void FakePro630Controller::ServeConnection(int fd, int id) {
  std::string buffer;
  char chunk[4096];
  bool open = true;
  while (open) {
    const ssize_t n = ::recv(fd, chunk, sizeof(chunk), 0);
    if (n <= 0) break;
    buffer.append(chunk, static_cast<size_t>(n));
    for (;;) {
      const size_t paren = buffer.find(')');
      const size_t newline = buffer.find('\n');
      std::string text;
      if (newline != std::string::npos && (paren == std::string::npos || newline < paren)) {
        text = buffer.substr(0, newline + 1);
        buffer.erase(0, newline + 1);
        if (absl::StripAsciiWhitespace(text).empty()) continue;
      } else if (paren != std::string::npos) {
        size_t end = paren + 1;
        if (end < buffer.size() && buffer[end] == '\r') ++end;
        if (end < buffer.size() && buffer[end] == '\n') ++end;
        text = buffer.substr(0, end);
        buffer.erase(0, end);
      } else if (buffer.size() > 4096) {
        text.swap(buffer);
      } else {
        break;
      }
      std::string name;
      std::vector<std::string> args;
      const bool parsed = ParseRequest(text, &name, &args);
      std::optional<InjectedFault> fault;
      Responsiveness mode = Responsiveness::kNormal;
      {
        absl::MutexLock lock(&mu_);
        mode = responsiveness_;
        commands_.push_back({text, parsed ? name : "", id, absl::Now()});
        if (!faults_.empty() && (faults_.front().command.empty() || faults_.front().command == name)) {
          fault = faults_.front();
          faults_.pop_front();
        }
      }
      if ((fault && fault->kind == FaultKind::kDropConnection) || mode == Responsiveness::kDisconnected) {
        open = false;
        break;
      }
      if (mode == Responsiveness::kFrozen) continue;
      std::string reply = Execute(name, args, parsed, text);
      if (mode == Responsiveness::kGarbage) reply = "\x15#\xfe~~ \x03";
      if (fault) {
        switch (fault->kind) {
          case FaultKind::kNoReply:
            reply.clear();
            break;
          case FaultKind::kTruncateReply:
            if (!reply.empty()) reply.pop_back();
            break;
          case FaultKind::kGarbagePrefix:
            reply = fault->text + reply;
            break;
          case FaultKind::kReplaceReply:
            reply = fault->text;
            break;
          case FaultKind::kDropConnection:
            break;
        }
      }
      if (!reply.empty()) SendReply(fd, reply);
    }
  }
  absl::MutexLock lock(&mu_);
  for (auto& connection : connections_) {
    if (connection->id == id) connection->fd = -1;
  }
  ::close(fd);
}

absl::Duration FakePro630Controller::MoveDuration(const Joints6Deg& from, const Joints6Deg& to,
                                                  int speed) const {
  double largest = 0.0;
  for (int i = 0; i < 6; ++i) largest = std::max(largest, std::abs(to[i] - from[i]));
  const double speed_deg_per_s = options_.full_speed_deg_per_s * speed / 2000.0;
  return absl::Seconds(largest / speed_deg_per_s / options_.time_scale);
}

void FakePro630Controller::AdvanceLocked(absl::Time now) {
  while (active_ && now >= active_->start + active_->duration) {
    angles_ = active_->to;
    const absl::Time end = active_->start + active_->duration;
    motions_[active_->record].end = end;
    active_.reset();
    if (!queued_.empty()) {
      Motion next = queued_.front();
      queued_.pop_front();
      next.from = angles_;
      next.start = end;
      next.duration = MoveDuration(next.from, next.to, next.speed);
      motions_[next.record].from_deg = next.from;
      motions_[next.record].start = next.start;
      motions_[next.record].planned_end = next.start + next.duration;
      active_ = next;
    }
    motion_changed_.SignalAll();
  }
}

Joints6Deg FakePro630Controller::CurrentAnglesLocked(absl::Time now) const {
  if (!active_) return angles_;
  const double total = absl::ToDoubleSeconds(active_->duration);
  const double fraction =
      total <= 0.0 ? 1.0 : std::clamp(absl::ToDoubleSeconds(now - active_->start) / total, 0.0, 1.0);
  Joints6Deg current{};
  for (int i = 0; i < 6; ++i) current[i] = active_->from[i] + fraction * (active_->to[i] - active_->from[i]);
  return current;
}

void FakePro630Controller::StopMotionLocked(absl::Time now) {
  AdvanceLocked(now);
  if (active_) {
    angles_ = CurrentAnglesLocked(now);
    motions_[active_->record].end = now;
    motions_[active_->record].stopped = true;
    active_.reset();
  }
  for (const Motion& queued : queued_) {
    motions_[queued.record].start = now;
    motions_[queued.record].end = now;
    motions_[queued.record].stopped = true;
  }
  queued_.clear();
  motion_changed_.SignalAll();
}

std::string FakePro630Controller::Execute(const std::string& name, const std::vector<std::string>& args,
                                          bool parsed, absl::string_view text) {
  (void)text;
  if (!parsed) return "error:malformed request";
  const int expected = ArgCount(name);
  if (expected < 0) return absl::StrCat(name, ":error unknown command");
  if (static_cast<int>(args.size()) != expected) {
    return absl::StrCat(name, ":error expected ", expected, " arguments, got ", args.size());
  }
  std::vector<double> numbers;
  for (size_t i = 0; i < args.size(); ++i) {
    double value = 0.0;
    if (!absl::SimpleAtod(args[i], &value) || !std::isfinite(value)) {
      return absl::StrCat(name, ":error argument ", i + 1, " ('", args[i], "') is not a number");
    }
    numbers.push_back(value);
  }

  absl::MutexLock lock(&mu_);
  const absl::Time now = absl::Now();
  AdvanceLocked(now);
  if (name == "power_on") {
    powered_ = true;
    return "power_on:[ok]";
  }
  if (name == "power_off") {
    StopMotionLocked(now);
    powered_ = false;
    enabled_ = false;
    return "power_off:[ok]";
  }
  if (name == "is_power_on") return absl::StrCat("is_power_on:", powered_ ? 1 : 0);
  if (name == "state_on") {
    if (!powered_) return "state_on:error robot is not powered, run power_on() first";
    enabled_ = true;
    return "state_on:[ok]";
  }
  if (name == "state_off") {
    StopMotionLocked(now);
    enabled_ = false;
    return "state_off:[ok]";
  }
  if (name == "start_robot") {
    powered_ = true;
    enabled_ = true;
    return "start_robot:[ok]";
  }
  if (name == "state_check") return absl::StrCat("state_check:", enabled_ ? 1 : 0);
  if (name == "get_angles") {
    if (!powered_) return absl::StrCat("get_angles:", kSentinel);
    return absl::StrCat("get_angles:", FormatList(CurrentAnglesLocked(now)));
  }
  if (name == "get_coords") {
    if (!powered_) return absl::StrCat("get_coords:", kSentinel);
    return absl::StrCat("get_coords:", FormatList(ForwardKinematicsMmDeg(CurrentAnglesLocked(now))));
  }
  if (name == "check_running") return absl::StrCat("check_running:", active_ ? 1 : 0);
  if (name == "task_stop") {
    StopMotionLocked(now);
    return "task_stop:[ok]";
  }
  if (name == "wait_command_done") {
    for (;;) {
      AdvanceLocked(absl::Now());
      if (!active_ || shutting_down_) break;
      absl::Time until = active_->start + active_->duration;
      for (const Motion& queued : queued_) until += MoveDuration(active_->to, queued.to, queued.speed);
      motion_changed_.WaitWithDeadline(&mu_, until);
    }
    return "wait_command_done:0";
  }
  if (name == "set_free_move") {
    if (numbers[0] != 0.0 && numbers[0] != 1.0) return absl::StrCat(name, ":error mode ", args[0], " must be 0 or 1");
    if (numbers[0] == 1.0 && !enabled_) return "set_free_move:error robot not enabled";
    StopMotionLocked(now);
    free_move_ = numbers[0] == 1.0;
    return "set_free_move:[ok]";
  }
  if (name == "set_digital_out" || name == "get_digital_out") {
    const double pin = numbers[0];
    if (pin != std::floor(pin) || pin < 0 || pin > 63) {
      return absl::StrCat(name, ":error pin ", args[0], " is outside 0..63");
    }
    if (name == "get_digital_out") {
      return absl::StrCat("get_digital_out:", digital_out_[static_cast<int>(pin)] ? 1 : 0);
    }
    if (numbers[1] != 0.0 && numbers[1] != 1.0) {
      return absl::StrCat(name, ":error signal ", args[1], " must be 0 or 1");
    }
    digital_out_[static_cast<int>(pin)] = numbers[1] == 1.0;
    if (options_.gripper_mode == FakeGripperMode::kIo && (pin == 16 || pin == 17)) {
      const bool close_pin = digital_out_[16];
      const bool open_pin = digital_out_[17];
      if (close_pin && open_pin) {
        ++gripper_pin_conflicts_;
      } else if (close_pin || open_pin) {
        DriveJawLocked(close_pin, now);
      }
    }
    return "set_digital_out:[ok]";
  }
  if (name == "set_gripper_state") {
    if (numbers[0] != 0.0 && numbers[0] != 1.0) {
      return absl::StrCat(name, ":error state ", args[0], " must be 0 (open) or 1 (close)");
    }
    if (numbers[1] != std::floor(numbers[1]) || numbers[1] < 1 || numbers[1] > 100) {
      return absl::StrCat(name, ":error speed ", args[1], " is outside 1..100");
    }
    if (args[0].find('.') != std::string::npos || args[1].find('.') != std::string::npos) {
      return absl::StrCat(name, ":error expected integers, got '", args[0], "', '", args[1], "'");
    }
    if (options_.gripper_mode != FakeGripperMode::kRs485) {
      return absl::StrCat(name,
                          ":error gripper is in IO mode (set_gripper_mode(0) and a power cycle for 485)");
    }
    DriveJawLocked(numbers[0] == 1.0, now);
    return "set_gripper_state:[ok]";
  }
  if (name == "set_angles" && free_move_) return "set_angles:error free-move mode is on";
  if (name == "set_angles") {
    Joints6Deg target{};
    for (int i = 0; i < 6; ++i) {
      if (numbers[i] < kLowerDeg[i] || numbers[i] > kUpperDeg[i]) {
        return absl::StrCat("set_angles:error J", i + 1, " angle ", args[i], " is outside [", kLowerDeg[i],
                            ", ", kUpperDeg[i], "]");
      }
      target[i] = numbers[i];
    }
    const double speed = numbers[6];
    if (speed != std::floor(speed) || speed < 1 || speed > 2000) {
      return absl::StrCat("set_angles:error speed ", args[6], " is outside 1..2000");
    }
    if (!powered_ || !enabled_) return "set_angles:error robot is not enabled, run state_on() first";
    Motion motion;
    motion.to = target;
    motion.speed = static_cast<int>(speed);
    const GripperJaw jaw = JawLocked(now);
    if (jaw == GripperJaw::kOpening || jaw == GripperJaw::kClosing) ++moves_during_gripper_travel_;
    RecordedMotion record;
    record.to_deg = target;
    record.speed = motion.speed;
    record.received = now;
    record.end = absl::InfiniteFuture();
    motion.record = motions_.size();
    if (!active_) {
      motion.from = angles_;
      motion.start = now;
      motion.duration = MoveDuration(motion.from, motion.to, motion.speed);
      record.from_deg = motion.from;
      record.start = motion.start;
      record.planned_end = motion.start + motion.duration;
      motions_.push_back(record);
      active_ = motion;
    } else {
      record.start = absl::InfiniteFuture();
      record.planned_end = absl::InfiniteFuture();
      motions_.push_back(record);
      queued_.push_back(motion);
    }
    motion_changed_.SignalAll();
    return "set_angles:[ok]";
  }
  return absl::StrCat(name, ":error unknown command");
}

GripperJaw FakePro630Controller::JawLocked(absl::Time now) const {
  if (!jaw_closing_) return GripperJaw::kUnknown;
  if (now < jaw_arrival_) return *jaw_closing_ ? GripperJaw::kClosing : GripperJaw::kOpening;
  return *jaw_closing_ ? GripperJaw::kClosed : GripperJaw::kOpen;
}

void FakePro630Controller::DriveJawLocked(bool close, absl::Time now) {
  if (jaw_closing_ && *jaw_closing_ == close) return;
  jaw_closing_ = close;
  jaw_arrival_ = now + absl::Seconds(options_.gripper_travel_s / options_.time_scale);
}

GripperJaw FakePro630Controller::gripper_jaw() const {
  absl::MutexLock lock(&mu_);
  return JawLocked(absl::Now());
}

int FakePro630Controller::gripper_pin_conflicts() const {
  absl::MutexLock lock(&mu_);
  return gripper_pin_conflicts_;
}

int FakePro630Controller::moves_during_gripper_travel() const {
  absl::MutexLock lock(&mu_);
  return moves_during_gripper_travel_;
}

std::vector<RecordedCommand> FakePro630Controller::commands() const {
  absl::MutexLock lock(&mu_);
  return commands_;
}

std::vector<std::string> FakePro630Controller::command_texts() const {
  std::vector<std::string> texts;
  for (const RecordedCommand& command : commands()) {
    std::string text = command.text;
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    texts.push_back(text);
  }
  return texts;
}

std::vector<RecordedMotion> FakePro630Controller::motions() const {
  absl::MutexLock lock(&mu_);
  const_cast<FakePro630Controller*>(this)->AdvanceLocked(absl::Now());
  return motions_;
}

int FakePro630Controller::connections_accepted() const {
  absl::MutexLock lock(&mu_);
  return next_connection_id_ - 1;
}

void FakePro630Controller::ClearRecords() {
  absl::MutexLock lock(&mu_);
  commands_.clear();
}

void FakePro630Controller::InjectFault(const InjectedFault& fault) {
  absl::MutexLock lock(&mu_);
  faults_.push_back(fault);
}

void FakePro630Controller::DropAllConnections() {
  absl::MutexLock lock(&mu_);
  for (auto& connection : connections_) {
    if (connection->fd >= 0) ::shutdown(connection->fd, SHUT_RDWR);
  }
}

void FakePro630Controller::SetResponsiveness(Responsiveness mode) {
  absl::MutexLock lock(&mu_);
  responsiveness_ = mode;
  if (mode == Responsiveness::kDisconnected) {
    for (auto& connection : connections_) {
      if (connection->fd >= 0) ::shutdown(connection->fd, SHUT_RDWR);
    }
  }
}

void FakePro630Controller::SetReplySegmentBytes(int bytes) {
  absl::MutexLock lock(&mu_);
  reply_segment_bytes_ = bytes;
}

void FakePro630Controller::SetPowered(bool powered) {
  absl::MutexLock lock(&mu_);
  if (!powered) {
    StopMotionLocked(absl::Now());
    enabled_ = false;
  }
  powered_ = powered;
}

void FakePro630Controller::SetEnabled(bool enabled) {
  absl::MutexLock lock(&mu_);
  if (!enabled) StopMotionLocked(absl::Now());
  enabled_ = enabled;
}

bool FakePro630Controller::powered() const {
  absl::MutexLock lock(&mu_);
  return powered_;
}

bool FakePro630Controller::enabled() const {
  absl::MutexLock lock(&mu_);
  return enabled_;
}

bool FakePro630Controller::digital_out(int pin) const {
  absl::MutexLock lock(&mu_);
  auto it = digital_out_.find(pin);
  return it != digital_out_.end() && it->second;
}

absl::Status FakePro630Controller::MoveByHand(const Joints6Deg& angles_deg) {
  absl::MutexLock lock(&mu_);
  if (!free_move_) return absl::FailedPreconditionError("the arm is not in free-drive (set_free_move(1))");
  for (int i = 0; i < 6; ++i) {
    if (angles_deg[i] < kLowerDeg[i] || angles_deg[i] > kUpperDeg[i]) {
      return absl::InvalidArgumentError(absl::StrCat("J", i + 1, " ", angles_deg[i], " deg is outside its limits"));
    }
  }
  angles_ = angles_deg;
  return absl::OkStatus();
}

bool FakePro630Controller::free_move() const {
  absl::MutexLock lock(&mu_);
  return free_move_;
}

Joints6Deg FakePro630Controller::angles_deg() const {
  absl::MutexLock lock(&mu_);
  const_cast<FakePro630Controller*>(this)->AdvanceLocked(absl::Now());
  return CurrentAnglesLocked(absl::Now());
}

bool FakePro630Controller::running() const {
  absl::MutexLock lock(&mu_);
  const_cast<FakePro630Controller*>(this)->AdvanceLocked(absl::Now());
  return active_.has_value();
}

bool FakePro630Controller::WaitForCommand(absl::string_view name, int count, absl::Duration timeout) const {
  struct Query {
    const FakePro630Controller* self;
    absl::string_view name;
    int count;
  } query{this, name, count};
  // absl::Mutex re-evaluates the condition whenever the lock is released, i.e. after every recorded command.
  const auto enough = +[](Query* q) {
    int seen = 0;
    for (const RecordedCommand& command : q->self->commands_) seen += command.name == q->name ? 1 : 0;
    return seen >= q->count;
  };
  absl::MutexLock lock(&mu_);
  return mu_.AwaitWithTimeout(absl::Condition(enough, &query), timeout);
}

Joints6Deg FakePro630Controller::ForwardKinematicsMmDeg(const Joints6Deg& q) {
  // Official modified-DH table (reference §2.1): rows (alpha_{i-1} deg, a_{i-1} mm, d_i mm).
  constexpr double kRows[6][3] = {{0, 0, 205},  {-90, 0, 0},  {0, 269, 0},
                                  {0, 266, 88}, {-90, 0, 95}, {90, 0, 53}};
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) t = t * MdhLink(kRows[i][0], kRows[i][1], kRows[i][2], q[i]);
  const Eigen::Matrix3d r = t.block<3, 3>(0, 0);
  const double ry = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double rx = std::atan2(r(2, 1), r(2, 2));
  const double rz = std::atan2(r(1, 0), r(0, 0));
  constexpr double kDeg = 180.0 / M_PI;
  return {t(0, 3), t(1, 3), t(2, 3), rx * kDeg, ry * kDeg, rz * kDeg};
}

}  // namespace exs2d::arm_gateway::elephant::testing
