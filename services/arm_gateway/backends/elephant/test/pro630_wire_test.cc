#include "services/arm_gateway/backends/elephant/pro630_wire.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::arm_gateway::elephant {
namespace {

TEST(FormatRequestNumberTest, AtMostThreeDecimalsLikePymycobot) {
  EXPECT_EQ(FormatRequestNumber(50.5), "50.5");
  EXPECT_EQ(FormatRequestNumber(-90.0), "-90.0");
  EXPECT_EQ(FormatRequestNumber(0.0), "0.0");
  EXPECT_EQ(FormatRequestNumber(0.12345), "0.123");
  EXPECT_EQ(FormatRequestNumber(-0.0004), "0.0");
  EXPECT_EQ(FormatRequestNumber(179.9999), "180.0");
  EXPECT_EQ(FormatRequestNumber(12.340), "12.34");
}

TEST(FormatRequestTest, NameArgsNewline) {
  EXPECT_EQ(FormatRequest("get_angles", {}), "get_angles()\n");
  EXPECT_EQ(FormatRequest("set_digital_out", {"0", "1"}), "set_digital_out(0,1)\n");
}

TEST(ParseList6Test, ParsesControllerFormat) {
  auto parsed = ParseList6("[0.174058, 0.520382, -0.07874, 0.092855, 0.0, 0.030356]");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_DOUBLE_EQ((*parsed)[0], 0.174058);
  EXPECT_DOUBLE_EQ((*parsed)[2], -0.07874);
  EXPECT_DOUBLE_EQ((*parsed)[5], 0.030356);
  EXPECT_TRUE(ParseList6("[1,2,3,4,5,6]").ok());
}

TEST(ParseList6Test, RejectsWrongShapes) {
  EXPECT_FALSE(ParseList6("[1, 2, 3, 4, 5]").ok());
  EXPECT_FALSE(ParseList6("[1, 2, 3, 4, 5, 6, 7]").ok());
  EXPECT_FALSE(ParseList6("1, 2, 3, 4, 5, 6").ok());
  EXPECT_FALSE(ParseList6("[1, 2, x, 4, 5, 6]").ok());
  EXPECT_FALSE(ParseList6("[1, 2, nan, 4, 5, 6]").ok());
  EXPECT_FALSE(ParseList6("[ok]").ok());
}

TEST(InvalidSentinelTest, RecognizesOnlyTheSentinel) {
  EXPECT_TRUE(IsInvalidSentinel(kPro630InvalidSentinel));
  EXPECT_TRUE(IsInvalidSentinel(*ParseList6("[-1.0, -2.0, -3.0, -4.0, -1.0, -1.0]")));
  EXPECT_FALSE(IsInvalidSentinel({-1.0, -2.0, -3.0, -4.0, -1.0, -1.5}));
}

TEST(WireCoordsTest, RotationIsRzRyRxInDegreesAndMillimetres) {
  const Eigen::Isometry3d pose = WireCoordsToPose({100.0, -200.0, 300.0, 90.0, 0.0, 0.0});
  EXPECT_TRUE(pose.translation().isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
  // Rx(90): y goes to z.
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  const Eigen::Isometry3d yaw = WireCoordsToPose({0, 0, 0, 0, 0, 90.0});
  EXPECT_TRUE((yaw.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(WireCoordsTest, RoundTrips) {
  const WireList6 coords = {311.7, 43.2, 441.1, 178.98, -0.28, 113.03};
  const WireList6 back = PoseToWireCoords(WireCoordsToPose(coords));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], coords[i], 1e-9) << i;
}

TEST(UnitsTest, DegreesRadians) {
  EXPECT_DOUBLE_EQ(DegreesToRadians(180.0), M_PI);
  EXPECT_DOUBLE_EQ(RadiansToDegrees(M_PI / 2), 90.0);
}

}  // namespace
}  // namespace exs2d::arm_gateway::elephant
