#include "common/robot/analytic_ik.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace exs2d::robot {
namespace {

using Joints = Eigen::Matrix<double, 6, 1>;

constexpr double kHalfPi = M_PI / 2;
constexpr double kFkTolerance = 1e-6;

double Wrap(double angle) {
  angle = std::remainder(angle, 2 * M_PI);  // [-pi, pi]
  return angle <= -M_PI ? angle + 2 * M_PI : angle;
}

Eigen::Isometry3d Rx(double angle) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()));
}
Eigen::Isometry3d Rz(double angle) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
}
Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double position = (a.translation() - b.translation()).norm();
  const double rotation = (a.linear() - b.linear()).cwiseAbs().maxCoeff();
  return std::max(position, rotation);
}

}  // namespace

AnalyticIk::AnalyticIk(std::shared_ptr<const RobotModel> model, const Pro630Geometry& geometry)
    : model_(std::move(model)), geometry_(geometry), last_body_in_tool_(model_->tool_in_last_body().inverse()) {
  for (int i = 0; i < 6; ++i) {
    lower_[i] = model_->joints()[i].lower;
    upper_[i] = model_->joints()[i].upper;
  }
}

absl::StatusOr<std::unique_ptr<AnalyticIk>> AnalyticIk::Create(std::shared_ptr<const RobotModel> model,
                                                               const Pro630Geometry& geometry) {
  if (model == nullptr) return absl::InvalidArgumentError("model: null");
  if (model->dof() != 6) return absl::InvalidArgumentError(absl::StrCat("model: ", model->dof(), " joints, not 6"));
  for (const JointInfo& joint : model->joints()) {
    if (joint.type == JointType::kPrismatic) {
      return absl::InvalidArgumentError(absl::StrCat("model: joint ", joint.name, " is prismatic"));
    }
  }
  auto ik = std::unique_ptr<AnalyticIk>(new AnalyticIk(std::move(model), geometry));
  // The model must be this MDH chain: compare forward kinematics at fixed configurations.
  const double deg = M_PI / 180;
  const Joints tests[] = {
      Joints::Zero(),
      (Joints() << 0, -90 * deg, 0, -90 * deg, 0, 0).finished(),
      (Joints() << 30 * deg, -120 * deg, 75 * deg, -40 * deg, 60 * deg, 20 * deg).finished(),
      (Joints() << -100 * deg, 45 * deg, -130 * deg, 70 * deg, -150 * deg, 160 * deg).finished(),
  };
  for (const Joints& q : tests) {
    const Eigen::Isometry3d expected = ik->FlangePose(q) * ik->model_->tool_in_last_body();
    const double error = PoseError(ik->model_->ToolPose(q), expected);
    if (error > kFkTolerance) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "model: its forward kinematics differ from the Pro 630 MDH table by %.3g (m or rad) at q = "
          "[%.3f %.3f %.3f %.3f %.3f %.3f] rad: not the chain this closed form solves",
          error, q[0], q[1], q[2], q[3], q[4], q[5]));
    }
  }
  return ik;
}

Eigen::Isometry3d AnalyticIk::FlangePose(const Joints& q) const {
  const Pro630Geometry& g = geometry_;
  return Translation(0, 0, g.d1) * Rz(q[0]) *                       // joint 1
         Rx(-kHalfPi) * Rz(q[1]) *                                  // joint 2
         Translation(g.a2, 0, 0) * Rz(q[2]) *                       // joint 3
         Translation(g.a3, 0, g.d4) * Rz(q[3]) *                    // joint 4
         Rx(-kHalfPi) * Translation(0, 0, g.d5) * Rz(q[4]) *        // joint 5
         Rx(kHalfPi) * Translation(0, 0, g.d6) * Rz(q[5]);          // joint 6
}

std::vector<Joints> AnalyticIk::SolveUnlimited(const Eigen::Isometry3d& tool_in_base) const {
  const Pro630Geometry& g = geometry_;
  std::vector<Joints> solutions;
  const Eigen::Isometry3d flange = tool_in_base * last_body_in_tool_;
  const Eigen::Matrix3d& rotation = flange.linear();
  const Eigen::Vector3d z6 = rotation.col(2);
  const Eigen::Vector3d p5 = flange.translation() - g.d6 * z6;
  const double r = std::hypot(p5.x(), p5.y());
  if (r < g.d4 - 1e-12) return solutions;  // Inside the cylinder of radius d4 about joint 1.
  const double phi = std::atan2(p5.y(), p5.x());
  const double alpha = std::asin(std::clamp(g.d4 / r, -1.0, 1.0));
  for (const double q1 : {phi - alpha, phi - M_PI + alpha}) {
    const Eigen::Vector3d n(-std::sin(q1), std::cos(q1), 0.0);  // Arm-plane normal (joint 2-4 axes).
    const double c5 = std::clamp(z6.dot(n), -1.0, 1.0);
    const Eigen::Vector3d n6 = rotation.transpose() * n;
    for (const double q5 : {std::acos(c5), -std::acos(c5)}) {
      const double s5 = std::sin(q5);
      const double q6 = std::abs(s5) > 1e-10 ? std::atan2(n6.y() / s5, -n6.x() / s5) : 0.0;
      // Frame 4 in the frame before joint 2 (joint 1 turned): a planar 2R arm plus the offset d4.
      const Eigen::Isometry3d joint5 = Rx(-kHalfPi) * Translation(0, 0, g.d5) * Rz(q5);
      const Eigen::Isometry3d joint6 = Rx(kHalfPi) * Translation(0, 0, g.d6) * Rz(q6);
      const Eigen::Isometry3d before_joint2 = Translation(0, 0, g.d1) * Rz(q1) * Rx(-kHalfPi);
      const Eigen::Isometry3d frame4 = before_joint2.inverse() * flange * joint6.inverse() * joint5.inverse();
      const double px = frame4.translation().x(), py = frame4.translation().y();
      const double c3 = (px * px + py * py - g.a2 * g.a2 - g.a3 * g.a3) / (2 * g.a2 * g.a3);
      if (std::abs(c3) > 1.0 + 1e-9) continue;  // Out of the elbow's reach.
      const double q234 = std::atan2(frame4.linear()(1, 0), frame4.linear()(0, 0));
      const double elbow = std::acos(std::clamp(c3, -1.0, 1.0));
      for (const double q3 : {elbow, -elbow}) {
        const double q2 = std::atan2(py, px) - std::atan2(g.a3 * std::sin(q3), g.a2 + g.a3 * std::cos(q3));
        const double q4 = q234 - q2 - q3;
        Joints q;
        q << Wrap(q1), Wrap(q2), Wrap(q3), Wrap(q4), Wrap(q5), Wrap(q6);
        if (PoseError(FlangePose(q), flange) > kFkTolerance) continue;
        const bool duplicate = std::any_of(solutions.begin(), solutions.end(), [&](const Joints& s) {
          return (s - q).cwiseAbs().maxCoeff() < 1e-9;
        });
        if (!duplicate) solutions.push_back(q);
        if (elbow == 0.0) break;
      }
      if (std::abs(s5) <= 1e-10) break;  // q5 = 0 or pi: the two wrist branches coincide.
    }
  }
  return solutions;
}

bool AnalyticIk::IntoLimits(Joints* q) const {
  for (int i = 0; i < 6; ++i) {
    double best = 0.0;
    bool found = false;
    for (const double shift : {0.0, 2 * M_PI, -2 * M_PI}) {
      const double value = (*q)[i] + shift;
      if (value >= lower_[i] - 1e-9 && value <= upper_[i] + 1e-9) {
        best = std::clamp(value, lower_[i], upper_[i]);
        found = true;
        break;
      }
    }
    if (!found) return false;
    (*q)[i] = best;
  }
  return true;
}

std::vector<Joints> AnalyticIk::Solve(const Eigen::Isometry3d& tool_in_base) const {
  std::vector<Joints> solutions = SolveUnlimited(tool_in_base);
  solutions.erase(std::remove_if(solutions.begin(), solutions.end(), [&](Joints& q) { return !IntoLimits(&q); }),
                  solutions.end());
  return solutions;
}

bool AnalyticIk::Reaches(const Eigen::Isometry3d& tool_in_base) const {
  for (Joints& q : SolveUnlimited(tool_in_base)) {
    if (IntoLimits(&q)) return true;
  }
  return false;
}

}  // namespace exs2d::robot
