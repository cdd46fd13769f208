#include "common/robot/piecewise_linear.h"

#include <gtest/gtest.h>

#include <vector>

namespace exs2d::robot {
namespace {

TEST(PiecewiseLinearTest, HoldsOutsideTheKnotsAndInterpolatesBetween) {
  const std::vector<double> times = {0.0, 1.0, 3.0};
  Eigen::VectorXd q0(2), q1(2), q2(2);
  q0 << 0.0, 0.0;
  q1 << 1.0, -1.0;
  q2 << 3.0, 1.0;
  const std::vector<Eigen::VectorXd> q = {q0, q1, q2};
  const auto at = [&](double t) {
    const KnotSpan span = LocateKnotSpan(times, t);
    return JointsAt(span, q[span.before], q[span.after]);
  };
  EXPECT_TRUE(at(-1.0).isApprox(q0));
  EXPECT_TRUE(at(0.5).isApprox(Eigen::Vector2d(0.5, -0.5)));
  EXPECT_TRUE(at(1.0).isApprox(q1));
  EXPECT_TRUE(at(2.0).isApprox(Eigen::Vector2d(2.0, 0.0)));
  EXPECT_TRUE(at(3.0).isApprox(q2));
  EXPECT_TRUE(at(9.0).isApprox(q2));

  const KnotSpan start = LocateKnotSpan(times, 0.0);
  EXPECT_EQ(start.before, 0u);
  EXPECT_EQ(start.after, 1u) << "at the first knot the span is the first segment (its velocity)";
  EXPECT_DOUBLE_EQ(start.fraction, 0.0);
  EXPECT_DOUBLE_EQ(start.duration_s, 1.0);
  const KnotSpan end = LocateKnotSpan(times, 3.0);
  EXPECT_EQ(end.before, 2u);
  EXPECT_EQ(end.after, 2u);
  EXPECT_DOUBLE_EQ(end.duration_s, 0.0);
}

TEST(PiecewiseLinearTest, RepeatedTimesAndASingleKnotNeverDivideByZero) {
  const std::vector<double> dwell = {0.0, 1.0, 1.0, 2.0};
  const KnotSpan at_dwell = LocateKnotSpan(dwell, 1.0);
  EXPECT_EQ(at_dwell.before, 2u);
  EXPECT_EQ(at_dwell.after, 3u);
  EXPECT_DOUBLE_EQ(at_dwell.fraction, 0.0);
  EXPECT_GT(at_dwell.duration_s, 0.0);
  const KnotSpan single = LocateKnotSpan(std::vector<double>{0.5}, 0.5);
  EXPECT_EQ(single.before, 0u);
  EXPECT_EQ(single.after, 0u);
  const KnotSpan none = LocateKnotSpan(std::vector<double>{}, 0.5);
  EXPECT_EQ(none.before, 0u);
  EXPECT_EQ(none.after, 0u);
}

}  // namespace
}  // namespace exs2d::robot
