// The Pro 630's closed-form IK against the URDF model's forward kinematics (RobotModel::ToolPose) on
// thousands of random configurations within the joint limits: the configuration that made the pose is among
// the solutions, every solution reproduces the pose and respects the limits, up to 8 branches come back, and
// the numerical IK finds nothing where the closed form finds nothing.
#include "common/robot/analytic_ik.h"

#include <cmath>
#include <random>

#include "common/robot/inverse_kinematics.h"
#include "common/robot/test/test_paths.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::robot {
namespace {

using Joints = Eigen::Matrix<double, 6, 1>;
using ::testing::HasSubstr;

std::shared_ptr<const RobotModel> Robot() {
  static const std::shared_ptr<const RobotModel> robot =
      RobotModel::CreateFromUrdfFile(testing::Pro630UrdfPath(), RobotModelOptions{}).value();
  return robot;
}

Joints RandomJoints(const RobotModel& robot, std::mt19937* generator) {
  Joints q;
  for (int i = 0; i < 6; ++i) {
    q[i] = std::uniform_real_distribution<double>(robot.joints()[i].lower, robot.joints()[i].upper)(*generator);
  }
  return q;
}

double AngleDistance(const Joints& a, const Joints& b) {
  double worst = 0.0;
  for (int i = 0; i < 6; ++i) worst = std::max(worst, std::abs(std::remainder(a[i] - b[i], 2 * M_PI)));
  return worst;
}

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(), (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

TEST(AnalyticIkTest, TheFlangeOfTheMdhChainMatchesTheReferencePoses) {
  auto ik = AnalyticIk::Create(Robot());
  ASSERT_TRUE(ik.ok()) << ik.status();
  const double deg = M_PI / 180;
  // pro630-protocol-and-kinematics.md §2.2: upright [0,-90,0,-90,0,0] -> flange (0, 141, 835) mm.
  const Eigen::Vector3d upright = (*ik)->FlangePose((Joints() << 0, -90 * deg, 0, -90 * deg, 0, 0).finished()).translation();
  EXPECT_NEAR(upright.x(), 0.0, 1e-9);
  EXPECT_NEAR(upright.y(), 0.141, 1e-9);
  EXPECT_NEAR(upright.z(), 0.835, 1e-9);
  // All zero: stretched along +x, (535, 141, 110) mm.
  const Eigen::Vector3d zero = (*ik)->FlangePose(Joints::Zero()).translation();
  EXPECT_NEAR(zero.x(), 0.535, 1e-9);
  EXPECT_NEAR(zero.y(), 0.141, 1e-9);
  EXPECT_NEAR(zero.z(), 0.110, 1e-9);
}

TEST(AnalyticIkTest, EveryRandomConfigurationIsAmongTheSolutionsOfItsOwnPose) {
  auto ik = AnalyticIk::Create(Robot());
  ASSERT_TRUE(ik.ok()) << ik.status();
  std::mt19937 generator(42);
  constexpr int kSamples = 5000;
  int total_solutions = 0, eight = 0, worst_recovered = 0;
  double worst_fk = 0.0;
  for (int n = 0; n < kSamples; ++n) {
    const Joints q = RandomJoints(*Robot(), &generator);
    const Eigen::Isometry3d pose = Robot()->ToolPose(q);
    const std::vector<Joints> solutions = (*ik)->Solve(pose);
    ASSERT_FALSE(solutions.empty()) << "sample " << n << ": no solution for a pose the arm reached";
    double nearest = 1e9;
    for (const Joints& s : solutions) {
      nearest = std::min(nearest, AngleDistance(s, q));
      worst_fk = std::max(worst_fk, PoseError(Robot()->ToolPose(s), pose));
      EXPECT_TRUE(Robot()->WithinLimits(s)) << "sample " << n;
    }
    // Near the wrist singularity (q5 ~ 0) joints 4 and 6 trade angle: compare the pose instead.
    if (std::abs(std::sin(q[4])) > 1e-3) {
      EXPECT_LT(nearest, 1e-6) << "sample " << n << ": the generating configuration is not a solution";
    }
    if (nearest > 1e-6) ++worst_recovered;
    total_solutions += static_cast<int>(solutions.size());
    const size_t branches = (*ik)->SolveUnlimited(pose).size();
    EXPECT_LE(branches, 8u);
    eight += branches == 8 ? 1 : 0;
  }
  EXPECT_LT(worst_fk, 1e-6);
  EXPECT_LE(worst_recovered, kSamples / 100);
  // All 8 branches exist for most poses (before limits); for the rest the other shoulder side puts the wrist
  // beyond the elbow's reach (measured: 3187 of 5000 with seed 42).
  EXPECT_GT(eight, kSamples / 2);
  EXPECT_GT(total_solutions, kSamples);  // Usually several in-limit solutions per pose.
}

TEST(AnalyticIkTest, APoseOutOfReachHasNoSolution) {
  auto ik = AnalyticIk::Create(Robot());
  ASSERT_TRUE(ik.ok());
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1.5, 0.0, 0.3);
  EXPECT_TRUE((*ik)->Solve(far).empty());
  EXPECT_FALSE((*ik)->Reaches(far));
}

TEST(AnalyticIkTest, NumericalIkFindsNothingWhereTheClosedFormFindsNothing) {
  auto ik = AnalyticIk::Create(Robot());
  ASSERT_TRUE(ik.ok());
  IkOptions options;
  options.random_restarts = 20;
  auto numerical = InverseKinematics::Create(Robot(), options);
  ASSERT_TRUE(numerical.ok());
  std::mt19937 generator(7);
  int unreachable = 0, agreed = 0;
  for (int n = 0; n < 300; ++n) {
    // Top-down tool poses over a box larger than the arm's reach.
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = (Eigen::AngleAxisd(std::uniform_real_distribution<double>(-M_PI, M_PI)(generator),
                                       Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    pose.translation() = Eigen::Vector3d(std::uniform_real_distribution<double>(-0.8, 0.8)(generator),
                                         std::uniform_real_distribution<double>(-0.8, 0.8)(generator),
                                         std::uniform_real_distribution<double>(-0.1, 0.6)(generator));
    const bool closed = (*ik)->Reaches(pose);
    auto solved = (*numerical)->Solve(pose, Eigen::VectorXd::Zero(6));
    if (solved.ok()) {
      EXPECT_TRUE(closed) << "sample " << n << ": numerical IK reached a pose the closed form says is out of reach";
    }
    if (!closed) ++unreachable;
    if (closed == solved.ok()) ++agreed;
  }
  EXPECT_GT(unreachable, 10);  // The box holds unreachable poses, so the check means something.
  EXPECT_GT(agreed, 200);
}

TEST(AnalyticIkTest, AModelThatIsNotThisChainIsRefused) {
  auto ik = AnalyticIk::Create(Robot(), Pro630Geometry{0.205, 0.300, 0.266, 0.088, 0.095, 0.053});
  EXPECT_EQ(ik.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(ik.status().message(), HasSubstr("MDH"));
  EXPECT_EQ(AnalyticIk::Create(nullptr).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::robot
