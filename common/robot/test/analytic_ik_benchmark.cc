// Closed-form IK (analytic_ik.h: every solution of a pose) against today's numerical IK (inverse_kinematics.h:
// damped least squares from the current joints, one solution) on the same top-down tool poses over the sim
// cell's workspace, as the planner and the reach bound ask them.
//
// Run: build/bench/exs2d_common_analytic_ik_benchmark (from the repo root, or with EXS2D_SOURCE_DIR set).
#include <cmath>
#include <random>
#include <vector>

#include "benchmark/benchmark.h"
#include "common/robot/analytic_ik.h"
#include "common/robot/inverse_kinematics.h"
#include "common/robot/pose_utils.h"
#include "common/robot/test/test_paths.h"

namespace exs2d::robot {
namespace {

std::shared_ptr<const RobotModel> Robot() {
  static const std::shared_ptr<const RobotModel> robot =
      RobotModel::CreateFromUrdfFile(testing::Pro630UrdfPath(), RobotModelOptions{}).value();
  return robot;
}

// Reachable top-down poses in the base frame (the workspace seen from the left arm: x 0.14..0.49 m, y
// -0.65..0.25 m relative to its base, z 0.02..0.12 m), each with a random yaw.
const std::vector<Eigen::Isometry3d>& Poses() {
  static const std::vector<Eigen::Isometry3d> poses = [] {
    std::mt19937 generator(3);
    std::vector<Eigen::Isometry3d> out;
    while (out.size() < 256) {
      const Eigen::Vector3d p(std::uniform_real_distribution<double>(0.14, 0.49)(generator),
                              std::uniform_real_distribution<double>(-0.45, 0.25)(generator),
                              std::uniform_real_distribution<double>(0.02, 0.12)(generator));
      out.push_back(TopDownToolPose(p, std::uniform_real_distribution<double>(-M_PI, M_PI)(generator)));
    }
    return out;
  }();
  return poses;
}

void BM_AnalyticIkAllSolutions(benchmark::State& state) {
  auto ik = AnalyticIk::Create(Robot()).value();
  size_t i = 0, solutions = 0;
  for (auto _ : state) {
    auto result = ik->Solve(Poses()[i++ % Poses().size()]);
    solutions += result.size();
    benchmark::DoNotOptimize(result);
  }
  state.counters["solutions_per_pose"] = static_cast<double>(solutions) / state.iterations();
}
BENCHMARK(BM_AnalyticIkAllSolutions);

void BM_AnalyticIkReaches(benchmark::State& state) {
  auto ik = AnalyticIk::Create(Robot()).value();
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ik->Reaches(Poses()[i++ % Poses().size()]));
}
BENCHMARK(BM_AnalyticIkReaches);

void BM_NumericalIkOneSolution(benchmark::State& state) {
  auto ik = InverseKinematics::Create(Robot()).value();
  const double deg = M_PI / 180;
  Eigen::VectorXd seed(6);
  seed << 0, -100 * deg, 90 * deg, -80 * deg, -90 * deg, 0;  // Tool down over the table.
  size_t i = 0, found = 0;
  for (auto _ : state) {
    auto result = ik->Solve(Poses()[i++ % Poses().size()], seed);
    found += result.ok() ? 1 : 0;
    benchmark::DoNotOptimize(result);
  }
  state.counters["solved_fraction"] = static_cast<double>(found) / state.iterations();
}
BENCHMARK(BM_NumericalIkOneSolution);

}  // namespace
}  // namespace exs2d::robot

BENCHMARK_MAIN();
