// PlanRound on seeded scenes of the default cell (target: median <= 30 ms, p95 <= 150 ms) and IK per pose.
// Scenes: 6 blocks of 4 cm at seeded positions in the workspace; families (b) "blocks in places" (two
// independent ready subtasks) and (a) "stack" (a chain of two: pipelined). Arms start parked.
// Run with --benchmark_repetitions and read the median/p95 aggregates, or use the per-iteration counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {
namespace {

std::shared_ptr<const cell::CellModel> Cell() {
  static std::shared_ptr<const cell::CellModel> cell = [] {
    const char* root = std::getenv("EXS2D_SOURCE_DIR");
    const std::string path =
        (root != nullptr ? std::string(root) + "/" : std::string()) + "deploy/cells/sim_default.yaml";
    absl::StatusOr<cell::CellConfig> config = cell::LoadCellConfigFile(path);
    if (!config.ok()) {
      std::fprintf(stderr, "%s (set EXS2D_SOURCE_DIR or run from the repository root)\n",
                   std::string(config.status().message()).c_str());
      std::exit(1);
    }
    cell::CellModelOptions options;
    options.collision.padding_m = 0.0;  // As deployed (services/coordinator/config.yaml).
    return std::shared_ptr<const cell::CellModel>(*cell::CellModel::Create(*config, options));
  }();
  return cell;
}

RoundRequest Scene(uint32_t seed, bool chain, const RoundPlanner& planner) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.18, 0.45), yaw(-1.5, 1.5);
  RoundRequest request;
  std::vector<Eigen::Vector2d> used;
  // One arm must reach both ends of an action (no hand-over): subtask 0 stays on the left (+y), subtask 1 on
  // the right; a chain's shared target is in the band both arms reach.
  auto free_spot = [&](double y_min = -0.40, double y_max = 0.40) {
    std::uniform_real_distribution<double> band(y_min, y_max);
    for (;;) {
      Eigen::Vector2d p(x(rng), band(rng));
      if (std::all_of(used.begin(), used.end(),
                      [&](const Eigen::Vector2d& q) { return (p - q).norm() > 0.09; })) {
        used.push_back(p);
        return p;
      }
    }
  };
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector2d p = i == 0 ? free_spot(0.05, 0.40) : i == 1 ? free_spot(-0.40, -0.05) : free_spot();
    robot::BoxObstacle box;
    box.name = absl::StrCat("block", i);
    box.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(p.x(), p.y(), 0.02), yaw(rng));
    box.size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
    request.scene_boxes.push_back(box);
  }
  const Eigen::Vector2d target0 = chain ? free_spot(-0.08, 0.08) : free_spot(0.05, 0.40);
  const Eigen::Vector2d target1 = free_spot(-0.40, -0.05);
  for (int i = 0; i < 2; ++i) {
    const robot::BoxObstacle& box = request.scene_boxes[i];
    PickPlaceAction action;
    action.subtask_id = absl::StrCat("s", i);
    action.pick_position_m = box.pose_in_world.translation() + Eigen::Vector3d(0, 0, 0.02);
    action.pick_yaw_rad = std::atan2(box.pose_in_world.linear()(1, 0), box.pose_in_world.linear()(0, 0));
    action.pick_object_id = box.name;
    action.held_size_m = box.size_m;
    const Eigen::Vector2d target = chain ? target0 : (i == 0 ? target0 : target1);
    // Tool tip at release = object top, the object resting on its support (as grounding sends it).
    action.place_position_m = Eigen::Vector3d(target.x(), target.y(), chain ? 0.04 * (i + 1) : 0.04);
    if (chain && i == 1) action.place_target_id = request.scene_boxes[0].name;
    request.actions.push_back(action);
    domain::Subtask subtask;
    subtask.id = action.subtask_id;
    if (chain && i == 1) subtask.predecessors = {"s0"};
    request.subtasks.push_back(subtask);
  }
  for (size_t k = 0; k < planner.cell().arms().size(); ++k) {
    request.arms.push_back({planner.cell().arms()[k].name, planner.park_joints(static_cast<int>(k)), true});
  }
  return request;
}

void BM_PlanRound(benchmark::State& state) {
  const bool chain = state.range(0) == 1;
  RoundPlannerOptions options;
  options.joint.timeout_s = 1.0;
  std::unique_ptr<RoundPlanner> planner = *RoundPlanner::Create(Cell(), options);
  std::vector<RoundRequest> scenes;
  for (uint32_t seed = 1; seed <= 20; ++seed) scenes.push_back(Scene(seed, chain, *planner));
  size_t i = 0;
  int64_t pairs = 0, failures = 0, fallbacks = 0;
  for (auto _ : state) {
    const size_t scene = i++ % scenes.size();
    absl::StatusOr<RoundPlan> plan = planner->PlanRound(scenes[scene]);
    if (!plan.ok()) {
      // Diagnostics for the first pass over the scenes only.
      if (i <= scenes.size())
        std::fprintf(stderr, "scene %zu: %s\n", scene, plan.status().ToString().c_str());
      ++failures;
      continue;
    }
    pairs += plan->round.actions.size() == 2;
    fallbacks += plan->single_arm_fallback;
  }
  state.counters["pair_rate"] =
      benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kAvgIterations);
  state.counters["fallback_rate"] =
      benchmark::Counter(static_cast<double>(fallbacks), benchmark::Counter::kAvgIterations);
  state.counters["error_rate"] =
      benchmark::Counter(static_cast<double>(failures), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PlanRound)
    ->ArgName("chain")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->Repetitions(5)
    ->ComputeStatistics("p95", [](const std::vector<double>& v) {
      std::vector<double> sorted = v;
      std::sort(sorted.begin(), sorted.end());
      return sorted[static_cast<size_t>(0.95 * (sorted.size() - 1))];
    });

// One PlanRound per iteration over a fixed scene list: the per-iteration time distribution (median, p95)
// is what the target is about, so report it from a manual timer.
void BM_PlanRoundDistribution(benchmark::State& state) {
  RoundPlannerOptions options;
  options.joint.timeout_s = 1.0;
  std::unique_ptr<RoundPlanner> planner = *RoundPlanner::Create(Cell(), options);
  std::vector<RoundRequest> scenes;
  for (uint32_t seed = 1; seed <= 40; ++seed) scenes.push_back(Scene(seed, seed % 2 == 0, *planner));
  std::vector<double> times_ms;
  for (auto _ : state) {
    times_ms.clear();
    for (const RoundRequest& scene : scenes) {
      const auto start = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(planner->PlanRound(scene));
      times_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
  }
  std::sort(times_ms.begin(), times_ms.end());
  state.counters["median_ms"] = times_ms[times_ms.size() / 2];
  state.counters["p95_ms"] = times_ms[static_cast<size_t>(0.95 * (times_ms.size() - 1))];
  state.counters["max_ms"] = times_ms.back();
}
BENCHMARK(BM_PlanRoundDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_InverseKinematicsPerPose(benchmark::State& state) {
  const cell::CellArm& arm = Cell()->arms()[0];
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(0.14, 0.49), y(-0.2, 0.45), z(0.02, 0.2), yaw(-1.5, 1.5);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 64; ++i)
    poses.push_back(robot::TopDownToolPose(Eigen::Vector3d(x(rng), y(rng), z(rng)), yaw(rng)));
  size_t i = 0;
  int64_t solved = 0;
  for (auto _ : state) {
    solved += arm.SolveIkInWorld(poses[i++ % poses.size()], arm.home_joints).ok();
  }
  state.counters["solved_rate"] =
      benchmark::Counter(static_cast<double>(solved), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_InverseKinematicsPerPose)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace exs2d::coordinator

BENCHMARK_MAIN();
