#include "common/robot/inverse_kinematics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "Eigen/Cholesky"
#include "absl/strings/str_cat.h"

namespace exs2d::robot {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

// Rotation error as a world-frame rotation vector taking `current` to `target`.
Eigen::Vector3d RotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd error(target * current.transpose());
  return error.axis() * error.angle();
}

}  // namespace

InverseKinematics::InverseKinematics(std::shared_ptr<const RobotModel> model, const IkOptions& options)
    : model_(std::move(model)), options_(options) {}

absl::StatusOr<std::unique_ptr<InverseKinematics>> InverseKinematics::Create(
    std::shared_ptr<const RobotModel> model, const IkOptions& options) {
  if (model == nullptr) return absl::InvalidArgumentError("model: must not be null");
  if (model->dof() == 0) return absl::InvalidArgumentError("model: has no movable joint");
  if (options.max_iterations <= 0) return absl::InvalidArgumentError("ik.max_iterations: must be > 0");
  if (!(options.position_tolerance_m > 0.0)) {
    return absl::InvalidArgumentError("ik.position_tolerance_m: must be > 0");
  }
  if (!(options.orientation_tolerance_rad > 0.0)) {
    return absl::InvalidArgumentError("ik.orientation_tolerance_rad: must be > 0");
  }
  if (!(options.damping > 0.0)) return absl::InvalidArgumentError("ik.damping: must be > 0");
  if (!(options.max_joint_step_rad > 0.0)) {
    return absl::InvalidArgumentError("ik.max_joint_step_rad: must be > 0");
  }
  if (!(options.orientation_weight_m > 0.0)) {
    return absl::InvalidArgumentError("ik.orientation_weight_m: must be > 0");
  }
  if (options.random_restarts < 0) return absl::InvalidArgumentError("ik.random_restarts: must be >= 0");
  return std::unique_ptr<InverseKinematics>(new InverseKinematics(std::move(model), options));
}

bool InverseKinematics::SolveFromSeed(const Eigen::Isometry3d& tool_in_base, const Eigen::VectorXd& seed,
                                      Eigen::VectorXd* solution) const {
  const int n = model_->dof();
  const Eigen::VectorXd lower = model_->lower_limits();
  const Eigen::VectorXd upper = model_->upper_limits();
  const double weight = options_.orientation_weight_m;
  Eigen::VectorXd q = seed.cwiseMax(lower).cwiseMin(upper);
  // Allocated once per descent, not per iteration.
  Eigen::MatrixXd jacobian(6, n);
  Eigen::MatrixXd normal(n, n);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(n);
  Eigen::VectorXd step(n);
  Eigen::Isometry3d pose;
  Eigen::Matrix<double, 6, 1> error;
  for (int iteration = 0; iteration <= options_.max_iterations; ++iteration) {
    model_->ToolPoseAndJacobian(q.data(), &pose, jacobian);
    const Eigen::Vector3d position_error = tool_in_base.translation() - pose.translation();
    const Eigen::Vector3d rotation_error = RotationError(tool_in_base.linear(), pose.linear());
    if (position_error.norm() < options_.position_tolerance_m &&
        rotation_error.norm() < options_.orientation_tolerance_rad) {
      *solution = q;
      return true;
    }
    if (iteration == options_.max_iterations) break;
    error << position_error, weight * rotation_error;
    jacobian.bottomRows<3>() *= weight;
    // Levenberg-Marquardt damping that grows with the error: robust far from the target, quadratic
    // convergence close to it.
    const double lambda = error.squaredNorm() + options_.damping * options_.damping;
    normal.noalias() = jacobian.transpose() * jacobian;
    normal.diagonal().array() += lambda;
    ldlt.compute(normal);
    step.noalias() = jacobian.transpose() * error;
    step = ldlt.solve(step);
    const double largest = step.cwiseAbs().maxCoeff();
    if (!std::isfinite(largest)) return false;
    if (largest > options_.max_joint_step_rad) step *= options_.max_joint_step_rad / largest;
    q = (q + step).cwiseMax(lower).cwiseMin(upper);
  }
  return false;
}

absl::StatusOr<Eigen::VectorXd> InverseKinematics::Solve(const Eigen::Isometry3d& tool_in_base,
                                                         const Eigen::VectorXd& primary_seed,
                                                         const std::vector<Eigen::VectorXd>& extra_seeds,
                                                         const IkAcceptFn& accept) const {
  const int n = model_->dof();
  if (!tool_in_base.matrix().allFinite()) {
    return absl::InvalidArgumentError("tool_pose: not finite");
  }
  auto check_seed = [n](const Eigen::VectorXd& seed, absl::string_view name) -> absl::Status {
    if (seed.size() != n) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": expected ", n, " joint values, got ", seed.size()));
    }
    if (!seed.allFinite()) return absl::InvalidArgumentError(absl::StrCat(name, ": not finite"));
    return absl::OkStatus();
  };
  if (absl::Status status = check_seed(primary_seed, "seed"); !status.ok()) return status;
  for (size_t i = 0; i < extra_seeds.size(); ++i) {
    if (absl::Status status = check_seed(extra_seeds[i], absl::StrCat("extra_seeds[", i, "]")); !status.ok()) {
      return status;
    }
  }
  // Far out of reach: no descent can converge, and the random restarts would all be spent for nothing.
  if (!model_->MayReach(tool_in_base, 10.0 * options_.position_tolerance_m)) {
    return absl::NotFoundError("ik: the tool pose is out of the arm's reach");
  }
  const Eigen::VectorXd lower = model_->lower_limits();
  const Eigen::VectorXd upper = model_->upper_limits();
  const Eigen::VectorXd reference = primary_seed.cwiseMax(lower).cwiseMin(upper);

  // Moves each revolute joint by a full turn toward the reference when that stays within the limits, so the
  // "closest" solution is not an artefact of where the descent happened to end.
  auto wrap_toward_reference = [&](Eigen::VectorXd* q) {
    for (int i = 0; i < n; ++i) {
      if (model_->joints()[i].type == JointType::kPrismatic) continue;
      for (double shift : {kTwoPi, -kTwoPi}) {
        const double candidate = (*q)[i] + shift;
        if (candidate >= lower[i] && candidate <= upper[i] &&
            std::abs(candidate - reference[i]) < std::abs((*q)[i] - reference[i])) {
          (*q)[i] = candidate;
        }
      }
    }
  };

  std::vector<Eigen::VectorXd> seeds;
  seeds.push_back(reference);
  for (const Eigen::VectorXd& seed : extra_seeds) seeds.push_back(seed);
  seeds.push_back((lower + upper) / 2.0);

  bool found = false;
  Eigen::VectorXd best;
  double best_distance = 0.0;
  auto consider = [&](const Eigen::VectorXd& seed) {
    Eigen::VectorXd q;
    if (!SolveFromSeed(tool_in_base, seed, &q)) return false;
    wrap_toward_reference(&q);
    if (accept != nullptr && !accept(q)) return false;
    const double distance = (q - reference).cwiseAbs().maxCoeff();
    if (!found || distance < best_distance) {
      found = true;
      best = q;
      best_distance = distance;
    }
    return true;
  };

  for (const Eigen::VectorXd& seed : seeds) {
    if (consider(seed) && options_.return_first_solution) return best;
  }
  if (found) return best;

  std::mt19937 generator(options_.random_seed);
  for (int restart = 0; restart < options_.random_restarts; ++restart) {
    Eigen::VectorXd seed(n);
    for (int i = 0; i < n; ++i) {
      seed[i] = std::uniform_real_distribution<double>(lower[i], upper[i])(generator);
    }
    if (consider(seed)) return best;
  }
  return absl::NotFoundError("ik: no joint solution reaches the tool pose within tolerance");
}

}  // namespace exs2d::robot
