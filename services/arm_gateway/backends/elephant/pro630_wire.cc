#include "services/arm_gateway/backends/elephant/pro630_wire.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace exs2d::arm_gateway::elephant {

std::string FormatRequestNumber(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.3f", value);
  std::string text(buffer);
  // Trim trailing zeros but keep one digit after the point, as Python's str(float) does.
  const size_t point = text.find('.');
  if (point != std::string::npos) {
    size_t last = text.find_last_not_of('0');
    if (last == point) ++last;
    text.erase(last + 1);
  }
  if (text == "-0.0") text = "0.0";
  return text;
}

std::string FormatRequest(absl::string_view name, const std::vector<std::string>& args) {
  return absl::StrCat(name, "(", absl::StrJoin(args, ","), ")\n");
}

absl::StatusOr<WireList6> ParseList6(absl::string_view value) {
  absl::string_view text = absl::StripAsciiWhitespace(value);
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') {
    return absl::InvalidArgumentError(absl::StrCat("expected a bracketed list, got '", value, "'"));
  }
  text = text.substr(1, text.size() - 2);
  const std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  if (parts.size() != kPro630JointCount) {
    return absl::InvalidArgumentError(
        absl::StrCat("expected ", kPro630JointCount, " numbers, got ", parts.size(), " in '", value, "'"));
  }
  WireList6 numbers{};
  for (size_t i = 0; i < parts.size(); ++i) {
    double number = 0.0;
    if (!absl::SimpleAtod(absl::StripAsciiWhitespace(parts[i]), &number) || !std::isfinite(number)) {
      return absl::InvalidArgumentError(
          absl::StrCat("element ", i, " is not a finite number in '", value, "'"));
    }
    numbers[i] = number;
  }
  return numbers;
}

bool IsInvalidSentinel(const WireList6& values) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::abs(values[i] - kPro630InvalidSentinel[i]) > 1e-9) return false;
  }
  return true;
}

double DegreesToRadians(double degrees) { return degrees * M_PI / 180.0; }
double RadiansToDegrees(double radians) { return radians * 180.0 / M_PI; }

Eigen::Isometry3d WireCoordsToPose(const WireList6& coords_mm_deg) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(coords_mm_deg[0], coords_mm_deg[1], coords_mm_deg[2]) / 1000.0;
  pose.linear() = (Eigen::AngleAxisd(DegreesToRadians(coords_mm_deg[5]), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(DegreesToRadians(coords_mm_deg[4]), Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(DegreesToRadians(coords_mm_deg[3]), Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  return pose;
}

WireList6 PoseToWireCoords(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d r = pose.linear();
  // R = Rz(c) Ry(b) Rx(a): r20 = -sin(b).
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  double roll = 0.0;
  double yaw = 0.0;
  if (std::abs(std::cos(pitch)) > 1e-9) {
    roll = std::atan2(r(2, 1), r(2, 2));
    yaw = std::atan2(r(1, 0), r(0, 0));
  } else {
    // Gimbal lock: only rz - rx (or rz + rx) is defined; put it all in rz.
    yaw = std::atan2(-r(0, 1), r(1, 1));
  }
  const Eigen::Vector3d t = pose.translation() * 1000.0;
  return {t.x(), t.y(), t.z(), RadiansToDegrees(roll), RadiansToDegrees(pitch), RadiansToDegrees(yaw)};
}

}  // namespace exs2d::arm_gateway::elephant
