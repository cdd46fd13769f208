// Text formatting and parsing for the Elephant Robotics Pro 630 TCP protocol on port 5001 (the controller's
// `ElephantRobot` socket API; facts in /work/shared/reference/pro630-protocol-and-kinematics.md §1).
//
// This file is the unit boundary: the wire speaks degrees and millimetres, everything returned from here is
// SI (radians, meters). Requests look like `name(arg1,arg2)\n`; replies look like `name:value` with no
// terminator.
//
// Thread-safety: pure functions.
//
// Status codes: Parse* return INVALID_ARGUMENT for text that is not the expected shape (the caller decides
// whether that is a transport problem); FormatRequestNumber is total for finite input.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_WIRE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_WIRE_H_

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::arm_gateway::elephant {

inline constexpr int kPro630JointCount = 6;
// Speed argument range of set_angles / set_coords / jog_* ([DOCSOCK]: 0 ~ 2000).
inline constexpr int kPro630MaxSpeedArg = 2000;

// Six wire numbers: joint angles in degrees, or a flange pose [x, y, z (mm), rx, ry, rz (deg)].
using WireList6 = std::array<double, kPro630JointCount>;

// The controller's "InvalidAngles()" reply for get_angles / get_coords.
inline constexpr WireList6 kPro630InvalidSentinel = {-1.0, -2.0, -3.0, -4.0, -1.0, -1.0};

// A number as pymycobot sends it (`str(round(v, 3))`): at most 3 decimals, trailing zeros trimmed but at
// least one decimal kept ("50.5", "-90.0", "0.123"); negative zero prints as "0.0". `value` must be finite.
std::string FormatRequestNumber(double value);

// `name(arg1,arg2,...)\n`.
std::string FormatRequest(absl::string_view name, const std::vector<std::string>& args);

// Parses a list value `[a, b, c, d, e, f]` (", " or "," separated, surrounding spaces tolerated) into six
// finite numbers. INVALID_ARGUMENT for anything else.
absl::StatusOr<WireList6> ParseList6(absl::string_view value);

// True when every element equals the invalid sentinel (to 1e-9).
bool IsInvalidSentinel(const WireList6& values);

double DegreesToRadians(double degrees);
double RadiansToDegrees(double radians);

// get_coords / set_coords pose convention (VERIFIED in the reference, §1.3): translation in mm, rotation
// R = Rz(rz) * Ry(ry) * Rx(rx) in degrees. Converted to/from an SI pose of the flange in the arm base frame.
Eigen::Isometry3d WireCoordsToPose(const WireList6& coords_mm_deg);
WireList6 PoseToWireCoords(const Eigen::Isometry3d& pose);

}  // namespace exs2d::arm_gateway::elephant

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_PRO630_WIRE_H_
