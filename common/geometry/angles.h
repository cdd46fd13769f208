// Angles modulo a symmetry period: the one place the sim's evaluator, grounding's place turns and the
// orchestrator's kit check compute "how far apart are two yaws when an object looks the same every
// `period` radians" (a block every quarter turn, an octagon every eighth, an asymmetric piece every full
// turn).
//
// Units: radians. A period <= 0 means "any yaw looks the same" (both functions return 0); a period above a
// full turn counts as a full turn.
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_GEOMETRY_ANGLES_H_
#define EXS2D_COMMON_GEOMETRY_ANGLES_H_

#include <algorithm>
#include <cmath>

namespace exs2d::geometry {

// `angle_rad` wrapped into (-period/2, period/2]: the signed turn of least magnitude equal to it modulo the
// period.
inline double WrapAngle(double angle_rad, double period_rad) {
  if (!(period_rad > 0.0)) return 0.0;
  const double period = std::min(period_rad, 2.0 * M_PI);
  double a = std::fmod(angle_rad, period);
  if (a <= -period / 2) a += period;
  if (a > period / 2) a -= period;
  return a;
}

// min_k |a - b - k * period|, in [0, period/2].
inline double YawDistance(double a_rad, double b_rad, double period_rad) {
  if (!(period_rad > 0.0)) return 0.0;
  const double period = std::min(period_rad, 2.0 * M_PI);
  double difference = std::fmod(a_rad - b_rad, period);
  if (difference < 0.0) difference += period;
  return std::min(difference, period - difference);
}

}  // namespace exs2d::geometry

#endif  // EXS2D_COMMON_GEOMETRY_ANGLES_H_
