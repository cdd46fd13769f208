#include "common/robot/inverse_kinematics.h"

#include <cmath>
#include <random>

#include "common/robot/pose_utils.h"
#include "common/robot/test/test_paths.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::robot {
namespace {

constexpr double kDeg = M_PI / 180.0;

class InverseKinematicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = RobotModel::CreateFromUrdfFile(testing::Pro630UrdfPath(), RobotModelOptions{});
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::move(model).value();
    auto ik = InverseKinematics::Create(model_);
    ASSERT_TRUE(ik.ok()) << ik.status();
    ik_ = std::move(ik).value();
  }

  Eigen::VectorXd RandomJoints(std::mt19937* generator) const {
    Eigen::VectorXd q(model_->dof());
    for (int i = 0; i < model_->dof(); ++i) {
      q[i] = std::uniform_real_distribution<double>(model_->joints()[i].lower, model_->joints()[i].upper)(*generator);
    }
    return q;
  }

  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<InverseKinematics> ik_;
};

TEST_F(InverseKinematicsTest, RoundTripsOneThousandRandomReachablePoses) {
  std::mt19937 generator(2026);
  // A fixed seed far from most targets: the solver has to travel, not just polish.
  const Eigen::VectorXd home = (Eigen::VectorXd(6) << 0, -90, 90, -90, -90, 0).finished() * kDeg;
  int solved = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q_true = RandomJoints(&generator);
    const Eigen::Isometry3d target = model_->ToolPose(q_true);
    absl::StatusOr<Eigen::VectorXd> q = ik_->Solve(target, home);
    ASSERT_TRUE(q.ok()) << "trial " << trial << ": " << q.status();
    const Eigen::Isometry3d reached = model_->ToolPose(*q);
    EXPECT_LT(PositionError(reached, target), 1e-3) << "trial " << trial;
    EXPECT_LT(OrientationError(reached, target), 0.5 * kDeg) << "trial " << trial;
    EXPECT_TRUE(model_->WithinLimits(*q)) << "trial " << trial;
    ++solved;
  }
  EXPECT_EQ(solved, 1000);
}

TEST_F(InverseKinematicsTest, ReturnsTheSolutionClosestToTheSeed) {
  std::mt19937 generator(5);
  int tested = 0;
  while (tested < 50) {
    const Eigen::VectorXd q_true = RandomJoints(&generator) * 0.8;  // Away from the limits.
    // Near a singularity the nearest solution is not unique: skip the wrist (J4, J6 aligned), elbow
    // (arm stretched) and shoulder (wrist on the J1 axis) singularities of this arm.
    const Eigen::Vector3d wrist = model_->LinkPose(q_true, "link5")->translation();
    if (std::abs(std::sin(q_true[4])) < 0.3 || std::abs(std::sin(q_true[2])) < 0.3 ||
        wrist.head<2>().norm() < 0.1) {
      continue;
    }
    const int trial = tested++;
    Eigen::VectorXd seed = q_true;
    for (int i = 0; i < 6; ++i) seed[i] += std::uniform_real_distribution<double>(-0.05, 0.05)(generator);
    absl::StatusOr<Eigen::VectorXd> q = ik_->Solve(model_->ToolPose(q_true), seed);
    ASSERT_TRUE(q.ok()) << q.status();
    EXPECT_LT((*q - q_true).cwiseAbs().maxCoeff(), 1e-3) << "trial " << trial;
  }
}

TEST_F(InverseKinematicsTest, PrefersSeedBranchAmongExtraSeeds) {
  // Two configurations of the same tool pose (elbow up / elbow down); the primary seed picks the branch.
  const Eigen::VectorXd elbow_up = (Eigen::VectorXd(6) << 0, -100, 100, -90, -90, 0).finished() * kDeg;
  const Eigen::Isometry3d target = model_->ToolPose(elbow_up);
  absl::StatusOr<Eigen::VectorXd> other = ik_->Solve(target, -elbow_up.cwiseProduct(
      (Eigen::VectorXd(6) << 0, 0.3, 1, 0.5, 1, 0).finished()));
  ASSERT_TRUE(other.ok()) << other.status();
  absl::StatusOr<Eigen::VectorXd> q = ik_->Solve(target, elbow_up, {*other});
  ASSERT_TRUE(q.ok()) << q.status();
  EXPECT_LT((*q - elbow_up).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(InverseKinematicsTest, UnreachablePoseIsNotFound) {
  const Eigen::Isometry3d target = TopDownToolPose(Eigen::Vector3d(1.2, 0.0, 0.1), 0.0);
  absl::StatusOr<Eigen::VectorXd> q = ik_->Solve(target, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(q.status().code(), absl::StatusCode::kNotFound);
  // Ruled out by the reach screen: no descent is run, so the accept filter is never consulted.
  int accept_calls = 0;
  const Eigen::Isometry3d just_out = TopDownToolPose(Eigen::Vector3d(0.64, 0.0, 0.052), 0.0);
  q = ik_->Solve(just_out, Eigen::VectorXd::Zero(6), {}, [&](const Eigen::VectorXd&) {
    ++accept_calls;
    return true;
  });
  EXPECT_EQ(q.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(q.status().message(), ::testing::HasSubstr("out of the arm's reach"));
  EXPECT_EQ(accept_calls, 0);
}

TEST_F(InverseKinematicsTest, AcceptCallbackFiltersSolutions) {
  const Eigen::VectorXd q_true = (Eigen::VectorXd(6) << 10, -80, 70, -80, -90, 20).finished() * kDeg;
  const Eigen::Isometry3d target = model_->ToolPose(q_true);
  absl::StatusOr<Eigen::VectorXd> rejected =
      ik_->Solve(target, q_true, {}, [](const Eigen::VectorXd&) { return false; });
  EXPECT_EQ(rejected.status().code(), absl::StatusCode::kNotFound);
  // Accept only solutions with J1 > 0: still solvable.
  absl::StatusOr<Eigen::VectorXd> accepted =
      ik_->Solve(target, q_true, {}, [](const Eigen::VectorXd& q) { return q[0] > 0.0; });
  ASSERT_TRUE(accepted.ok()) << accepted.status();
  EXPECT_GT((*accepted)[0], 0.0);
}

TEST_F(InverseKinematicsTest, RejectsBadSeedsAndOptions) {
  const Eigen::Isometry3d target = TopDownToolPose(Eigen::Vector3d(0.3, 0.0, 0.1), 0.0);
  EXPECT_EQ(ik_->Solve(target, Eigen::VectorXd::Zero(5)).status().code(), absl::StatusCode::kInvalidArgument);
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(6);
  nan[0] = std::nan("");
  EXPECT_EQ(ik_->Solve(target, nan).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ik_->Solve(target, Eigen::VectorXd::Zero(6), {Eigen::VectorXd::Zero(3)}).status().code(),
            absl::StatusCode::kInvalidArgument);
  IkOptions bad;
  bad.damping = 0.0;
  auto ik = InverseKinematics::Create(model_, bad);
  EXPECT_EQ(ik.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(ik.status().message(), ::testing::HasSubstr("damping"));
  EXPECT_EQ(InverseKinematics::Create(nullptr).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(InverseKinematicsTest, SolvesTopDownPosesOverTheTable) {
  const Eigen::VectorXd home = (Eigen::VectorXd(6) << 0, -90, 90, -90, -90, 0).finished() * kDeg;
  for (double x : {0.2, 0.35, 0.5}) {
    for (double yaw : {0.0, 1.0, -2.0}) {
      const Eigen::Isometry3d target = TopDownToolPose(Eigen::Vector3d(x, 0.1, 0.05), yaw);
      absl::StatusOr<Eigen::VectorXd> q = ik_->Solve(target, home);
      ASSERT_TRUE(q.ok()) << "x=" << x << " yaw=" << yaw << ": " << q.status();
      const Eigen::Isometry3d reached = model_->ToolPose(*q);
      EXPECT_LT(PositionError(reached, target), 1e-3);
      EXPECT_NEAR(reached.linear().col(2).z(), -1.0, 1e-6);
    }
  }
}

TEST(PoseUtilsTest, TopDownToolPosePointsDownWithYaw) {
  const Eigen::Isometry3d pose = TopDownToolPose(Eigen::Vector3d(0.1, 0.2, 0.3), 0.5);
  EXPECT_LT((pose.translation() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-15);
  EXPECT_LT((pose.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((pose.linear().col(0) - Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0)).norm(), 1e-12);
  EXPECT_NEAR(pose.linear().determinant(), 1.0, 1e-12);
}

TEST(PoseUtilsTest, OrientationErrorIsTheRotationAngle) {
  const Eigen::Isometry3d a = MakePoseXyzYaw(Eigen::Vector3d::Zero(), 0.0);
  EXPECT_NEAR(OrientationError(a, MakePoseXyzYaw(Eigen::Vector3d::Zero(), 0.3)), 0.3, 1e-12);
  EXPECT_NEAR(OrientationError(a, MakePoseXyzYaw(Eigen::Vector3d::Zero(), 1e-5)), 1e-5, 1e-12);
  EXPECT_NEAR(OrientationError(a, MakePoseXyzYaw(Eigen::Vector3d::Zero(), M_PI)), M_PI, 1e-9);
}

TEST(PoseUtilsTest, RpyRoundTripsAndMatchesTheControllerConvention) {
  // Upright flange per the reference: rpy (90, 0, -180) deg.
  const Eigen::Matrix3d upright = RotationFromRpy(Eigen::Vector3d(90, 0, -180) * kDeg);
  EXPECT_LT((upright * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  std::mt19937 generator(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d rpy(std::uniform_real_distribution<double>(-M_PI, M_PI)(generator),
                              std::uniform_real_distribution<double>(-M_PI / 2 + 0.01, M_PI / 2 - 0.01)(generator),
                              std::uniform_real_distribution<double>(-M_PI, M_PI)(generator));
    EXPECT_LT((RpyFromRotation(RotationFromRpy(rpy)) - rpy).norm(), 1e-9) << "trial " << trial;
  }
  const Eigen::Matrix3d locked = RotationFromRpy(Eigen::Vector3d(0.3, M_PI / 2, 0.5));
  EXPECT_LT((RotationFromRpy(RpyFromRotation(locked)) - locked).norm(), 1e-9);
}

}  // namespace
}  // namespace exs2d::robot
