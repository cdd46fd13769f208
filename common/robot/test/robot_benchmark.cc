// Speed of the robot library's hot paths: the dual-arm collision check per 12-D state (OMPL validity checker;
// docs/architecture.md §6 targets <= 10 us against ~21 boxes), minimum distance, IK per pose, FK and Jacobian.
//
// Run: build/bench/exs2d_common_robot_benchmark (from the repo root, or with EXS2D_SOURCE_DIR set).
#include <cmath>
#include <random>
#include <vector>

#include "benchmark/benchmark.h"
#include "common/robot/arm_collision_model.h"
#include "common/robot/cell_collision_checker.h"
#include "common/robot/inverse_kinematics.h"
#include "common/robot/pose_utils.h"
#include "common/robot/robot_model.h"
#include "common/robot/test/test_paths.h"

namespace exs2d::robot {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::shared_ptr<const RobotModel> Robot() {
  static const std::shared_ptr<const RobotModel> robot =
      RobotModel::CreateFromUrdfFile(testing::Pro630UrdfPath(), RobotModelOptions{}).value();
  return robot;
}

Eigen::VectorXd RandomJoints(const RobotModel& robot, std::mt19937* generator) {
  Eigen::VectorXd q(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) {
    q[i] = std::uniform_real_distribution<double>(robot.joints()[i].lower, robot.joints()[i].upper)(*generator);
  }
  return q;
}

// Table plus 20 blocks of 4 cm scattered over the default workspace: 21 boxes.
std::vector<BoxObstacle> ClutteredCell(std::mt19937* generator) {
  std::vector<BoxObstacle> boxes;
  BoxObstacle table;
  table.name = "table";
  table.pose_in_world.translation() = Eigen::Vector3d(0.2, 0.0, -0.025);
  table.size_m = Eigen::Vector3d(1.1, 1.4, 0.05);
  boxes.push_back(table);
  for (int i = 0; i < 20; ++i) {
    BoxObstacle block;
    block.name = "block";
    block.pose_in_world = MakePoseXyzYaw(
        Eigen::Vector3d(std::uniform_real_distribution<double>(0.14, 0.49)(*generator),
                        std::uniform_real_distribution<double>(-0.45, 0.45)(*generator), 0.02),
        std::uniform_real_distribution<double>(0.0, M_PI)(*generator));
    block.size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
    boxes.push_back(block);
  }
  return boxes;
}

std::unique_ptr<CellCollisionChecker> DualArmChecker(std::mt19937* generator, bool held) {
  std::shared_ptr<const ArmCollisionModel> arm = ArmCollisionModel::Create(Robot()).value();
  std::vector<ArmPlacement> arms;
  std::optional<HeldObject> held_object;
  if (held) held_object = HeldObject::BelowTool(Eigen::Vector3d(0.04, 0.04, 0.04));
  arms.push_back({"left", arm, MakePoseXyzYaw(Eigen::Vector3d(0, 0.25, 0), 0.0), held_object});
  arms.push_back({"right", arm, MakePoseXyzYaw(Eigen::Vector3d(0, -0.25, 0), 0.0), std::nullopt});
  return CellCollisionChecker::Create(std::move(arms), ClutteredCell(generator)).value();
}

// States a planner actually visits: random joint states near the arms' working poses (HOME +- 60 deg), so
// most are collision-free and every pair has to be tested.
std::vector<Eigen::VectorXd> WorkingStates(std::mt19937* generator, int count) {
  const Eigen::VectorXd home = (Eigen::VectorXd(6) << 0, -90, 90, -90, -90, 0).finished() * kDeg;
  std::vector<Eigen::VectorXd> states;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd state(12);
    for (int j = 0; j < 12; ++j) {
      state[j] = home[j % 6] + std::uniform_real_distribution<double>(-60 * kDeg, 60 * kDeg)(*generator);
    }
    states.push_back(state);
  }
  return states;
}

void BM_DualArmCollisionCheckWorkingStates(benchmark::State& state) {
  std::mt19937 generator(1);
  auto checker = DualArmChecker(&generator, state.range(0) != 0);
  const std::vector<Eigen::VectorXd> states = WorkingStates(&generator, 1024);
  size_t i = 0;
  int64_t free = 0;
  for (auto _ : state) {
    const bool ok = checker->IsCollisionFree(states[i].data());
    benchmark::DoNotOptimize(ok);
    free += ok;
    i = (i + 1) % states.size();
  }
  state.counters["free_fraction"] = static_cast<double>(free) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_DualArmCollisionCheckWorkingStates)->Arg(0)->Arg(1)->ArgName("held");

void BM_DualArmCollisionCheckFreeStatesOnly(benchmark::State& state) {
  std::mt19937 generator(2);
  auto checker = DualArmChecker(&generator, false);
  std::vector<Eigen::VectorXd> states;
  for (const Eigen::VectorXd& s : WorkingStates(&generator, 4096)) {
    if (checker->IsCollisionFree(s.data())) states.push_back(s);
  }
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker->IsCollisionFree(states[i].data()));
    i = (i + 1) % states.size();
  }
  state.counters["states"] = static_cast<double>(states.size());
}
BENCHMARK(BM_DualArmCollisionCheckFreeStatesOnly);

void BM_DualArmCollisionCheckUniformStates(benchmark::State& state) {
  std::mt19937 generator(3);
  auto checker = DualArmChecker(&generator, false);
  std::vector<Eigen::VectorXd> states;
  for (int i = 0; i < 1024; ++i) {
    Eigen::VectorXd s(12);
    s << RandomJoints(*Robot(), &generator), RandomJoints(*Robot(), &generator);
    states.push_back(s);
  }
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker->IsCollisionFree(states[i].data()));
    i = (i + 1) % states.size();
  }
}
BENCHMARK(BM_DualArmCollisionCheckUniformStates);

void BM_DualArmMinimumDistance(benchmark::State& state) {
  std::mt19937 generator(4);
  auto checker = DualArmChecker(&generator, false);
  const std::vector<Eigen::VectorXd> states = WorkingStates(&generator, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker->MinimumDistance(states[i]));
    i = (i + 1) % states.size();
  }
}
BENCHMARK(BM_DualArmMinimumDistance);

void BM_CreateCheckerWith21Boxes(benchmark::State& state) {
  std::mt19937 generator(5);
  std::shared_ptr<const ArmCollisionModel> arm = ArmCollisionModel::Create(Robot()).value();
  const std::vector<BoxObstacle> boxes = ClutteredCell(&generator);
  for (auto _ : state) {
    std::vector<ArmPlacement> arms;
    arms.push_back({"left", arm, MakePoseXyzYaw(Eigen::Vector3d(0, 0.25, 0), 0.0), std::nullopt});
    arms.push_back({"right", arm, MakePoseXyzYaw(Eigen::Vector3d(0, -0.25, 0), 0.0), std::nullopt});
    benchmark::DoNotOptimize(CellCollisionChecker::Create(std::move(arms), boxes));
  }
}
BENCHMARK(BM_CreateCheckerWith21Boxes);

void BM_IkTopDownWorkspacePose(benchmark::State& state) {
  auto ik = InverseKinematics::Create(Robot()).value();
  const Eigen::VectorXd home = (Eigen::VectorXd(6) << 0, -90, 90, -90, -90, 0).finished() * kDeg;
  std::mt19937 generator(6);
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < 256; ++i) {
    targets.push_back(TopDownToolPose(
        Eigen::Vector3d(std::uniform_real_distribution<double>(0.14, 0.49)(generator),
                        std::uniform_real_distribution<double>(-0.2, 0.2)(generator),
                        std::uniform_real_distribution<double>(0.02, 0.3)(generator)),
        std::uniform_real_distribution<double>(-M_PI, M_PI)(generator)));
  }
  size_t i = 0;
  int64_t solved = 0;
  for (auto _ : state) {
    solved += ik->Solve(targets[i], home).ok();
    i = (i + 1) % targets.size();
  }
  state.counters["solved_fraction"] = static_cast<double>(solved) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_IkTopDownWorkspacePose);

void BM_IkRandomReachablePose(benchmark::State& state) {
  auto ik = InverseKinematics::Create(Robot()).value();
  const Eigen::VectorXd home = (Eigen::VectorXd(6) << 0, -90, 90, -90, -90, 0).finished() * kDeg;
  std::mt19937 generator(7);
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < 256; ++i) targets.push_back(Robot()->ToolPose(RandomJoints(*Robot(), &generator)));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ik->Solve(targets[i], home));
    i = (i + 1) % targets.size();
  }
}
BENCHMARK(BM_IkRandomReachablePose);

void BM_ForwardKinematicsToolPose(benchmark::State& state) {
  std::mt19937 generator(8);
  const Eigen::VectorXd q = RandomJoints(*Robot(), &generator);
  for (auto _ : state) benchmark::DoNotOptimize(Robot()->ToolPose(q));
}
BENCHMARK(BM_ForwardKinematicsToolPose);

void BM_ForwardKinematicsAllBodies(benchmark::State& state) {
  std::mt19937 generator(9);
  const Eigen::VectorXd q = RandomJoints(*Robot(), &generator);
  std::vector<Eigen::Isometry3d> bodies(Robot()->num_bodies());
  for (auto _ : state) {
    Robot()->ComputeBodyPoses(q.data(), bodies.data());
    benchmark::DoNotOptimize(bodies.data());
  }
}
BENCHMARK(BM_ForwardKinematicsAllBodies);

void BM_Jacobian(benchmark::State& state) {
  std::mt19937 generator(10);
  const Eigen::VectorXd q = RandomJoints(*Robot(), &generator);
  for (auto _ : state) benchmark::DoNotOptimize(Robot()->Jacobian(q));
}
BENCHMARK(BM_Jacobian);

}  // namespace
}  // namespace exs2d::robot

BENCHMARK_MAIN();
