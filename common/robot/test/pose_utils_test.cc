// The pose helpers of common/robot: the tool-down cosine that the carry-tilt checks share.
#include "common/robot/pose_utils.h"

#include <gtest/gtest.h>

#include <cmath>

namespace exs2d::robot {
namespace {

TEST(ToolDownCosineTest, OneStraightDownZeroHorizontalCosineOfTheTiltBetween) {
  EXPECT_NEAR(ToolDownCosine(TopDownToolPose(Eigen::Vector3d(0.3, 0.1, 0.2), 0.7).linear()), 1.0, 1e-12);
  // Tool z along world +z: pointing straight up.
  EXPECT_NEAR(ToolDownCosine(Eigen::Matrix3d::Identity()), -1.0, 1e-12);
  const Eigen::Matrix3d down = TopDownToolPose(Eigen::Vector3d::Zero(), 0.0).linear();
  // Tilted about world x: the angle to world -z is the tilt, whatever the yaw.
  for (double tilt : {0.3, M_PI / 6.0, M_PI / 2.0}) {
    for (double yaw : {0.0, 1.2}) {
      const Eigen::Matrix3d tilted = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                                     Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                     down;
      EXPECT_NEAR(ToolDownCosine(tilted), std::cos(tilt), 1e-12) << tilt << " " << yaw;
    }
  }
}

}  // namespace
}  // namespace exs2d::robot
