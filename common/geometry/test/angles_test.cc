// Angles modulo a symmetry period: the signed wrap grounding turns a place by, and the distance the sim's
// evaluator and the orchestrator's kit check compare with a tolerance.
#include "common/geometry/angles.h"

#include <gtest/gtest.h>

#include <cmath>

namespace exs2d::geometry {
namespace {

TEST(AnglesTest, WrapAngleGivesTheSignedTurnOfLeastMagnitude) {
  EXPECT_NEAR(WrapAngle(M_PI / 2 + 0.1, M_PI / 2), 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.3, 2 * M_PI), -0.3, 1e-12);
  EXPECT_NEAR(WrapAngle(3 * M_PI / 4 - 0.01, M_PI / 2), M_PI / 4 - 0.01, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI / 4, M_PI / 2), M_PI / 4, 1e-12);  // (-p/2, p/2]: the lower end maps up
  EXPECT_NEAR(WrapAngle(7.0, 100.0), 7.0 - 2 * M_PI, 1e-12);     // a period above a full turn is a full turn
}

TEST(AnglesTest, APeriodOfZeroOrLessOrNanMeansEveryYawLooksTheSame) {
  for (double period : {0.0, -1.0, std::nan("")}) {
    EXPECT_EQ(WrapAngle(1.0, period), 0.0) << period;
    EXPECT_EQ(YawDistance(1.0, -2.0, period), 0.0) << period;
  }
}

TEST(AnglesTest, YawDistanceIsTheNearestSymmetricTurn) {
  EXPECT_NEAR(YawDistance(0.1, 0.0, M_PI / 2), 0.1, 1e-12);
  EXPECT_NEAR(YawDistance(M_PI / 2 - 0.1, 0.0, M_PI / 2), 0.1, 1e-12);   // a quarter turn less 0.1: 0.1 away
  EXPECT_NEAR(YawDistance(-3.0, 3.0, 2 * M_PI), 2 * M_PI - 6.0, 1e-12);  // across +-pi
  EXPECT_NEAR(YawDistance(M_PI / 4, 0.0, M_PI / 2), M_PI / 4, 1e-12);    // at most half a period
}

TEST(AnglesTest, YawDistanceIsTheMagnitudeOfTheWrappedDifference) {
  for (double period : {M_PI / 4, M_PI / 2, M_PI, 2 * M_PI}) {
    for (double a = -7.0; a <= 7.0; a += 0.37) {
      for (double b : {-2.5, 0.0, 0.4, 3.1}) {
        EXPECT_NEAR(YawDistance(a, b, period), std::abs(WrapAngle(a - b, period)), 1e-9)
            << a << " " << b << " " << period;
      }
    }
  }
}

}  // namespace
}  // namespace exs2d::geometry
