// PlanRound speed and success (issue 5 figure: on 100 seeded simulated scenes across the task families,
// median <= 30 ms and p95 <= 150 ms on the dev box, planning success >= 99%) and IK per pose.
//
// BM_PlanRoundFamilies: the first round of 25 seeded episodes of each task family (stack-blocks-in-zone,
// blocks-in-bowls, symmetric-letters, assemble-kit) from the real scene generators (testing/family_scenes.h:
// ground-truth scene boxes and oracle actions for every ready subtask and pipelining candidate, arms parked),
// each planned once. Counters: median/p95/max wall and thread-CPU ms, success_rate (a plan returned),
// dual_rate (two actions), fallback_rate (single_arm_fallback), per-family success, median trajectory
// duration (execution time of the round). With
// EXS2D_MOTION_BENCH_JSON=<path> it also writes every scene's outcome, time and error there as JSON (the
// 5 mm run). Arg padding_mm: the cell model's collision padding (5 = the service default, 0 and 10 compared).
// BM_PlanEpisodesFamilies: every round of the same episodes walked open loop; EXS2D_WALK_FIRST_SEED (1),
// EXS2D_WALK_EPISODES (25 per family) and EXS2D_WALK_MODE (optimal; any AllocationMode name) choose other
// seeds and the allocation, e.g. the 200-seed benchmark range of issue 20 (eval 3000..3199). Failed rounds
// and subtasks reported unplannable are printed with their round and reason.
// BM_PlanRound / BM_PlanRoundDistribution: the older synthetic scenes (6 blocks of 4 cm; two independent
// subtasks or a stack of two). Run from the repository root (or set EXS2D_SOURCE_DIR).
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "nlohmann/json.hpp"
#include "services/coordinator/motion/round_planner.h"
#ifdef EXS2D_HAVE_FAMILY_SCENES
#include "services/coordinator/motion/testing/family_scenes.h"
#endif

namespace exs2d::coordinator {
namespace {

// The default cell with `padding_m` of collision padding (cached per padding).
constexpr double kServicePaddingM = 0.005;  // services/coordinator/config.yaml collision_padding_m.

std::shared_ptr<const cell::CellModel> Cell(double padding_m = kServicePaddingM) {
  static std::map<double, std::shared_ptr<const cell::CellModel>> cells;
  auto cached = cells.find(padding_m);
  if (cached != cells.end()) return cached->second;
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
  options.collision.padding_m = padding_m;  // Service default: services/coordinator/config.yaml.
  std::shared_ptr<const cell::CellModel> cell(*cell::CellModel::Create(*config, options));
  cells[padding_m] = cell;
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

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(p * (values.size() - 1) + 0.5)];
}

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

#ifdef EXS2D_HAVE_FAMILY_SCENES
// Arg: collision padding in mm (services/coordinator/config.yaml collision_padding_m).
void BM_PlanRoundFamilies(benchmark::State& state) {
  RoundPlannerOptions options;
  options.joint.timeout_s = 0.5;  // As deployed (services/coordinator/config.yaml planner.timeout_s).
  const double padding_m = 1e-3 * static_cast<double>(state.range(0));
  std::unique_ptr<RoundPlanner> planner = *RoundPlanner::Create(Cell(padding_m), options);
  absl::StatusOr<std::vector<testing::FamilyScene>> scenes = testing::MakeFamilyScenes(*planner, 25);
  if (!scenes.ok()) {
    state.SkipWithError(std::string(scenes.status().message()).c_str());
    return;
  }
  std::vector<double> wall_ms, cpu_ms, durations_s;
  int successes = 0, duals = 0, fallbacks = 0;
  std::map<std::string, int> family_total, family_success;
  nlohmann::json records = nlohmann::json::array();
  for (auto _ : state) {
    wall_ms.clear();
    cpu_ms.clear();
    durations_s.clear();
    successes = duals = fallbacks = 0;
    family_total.clear();
    family_success.clear();
    records = nlohmann::json::array();
    for (const testing::FamilyScene& scene : *scenes) {
      const double cpu_start = ThreadCpuMs();
      const auto start = std::chrono::steady_clock::now();
      absl::StatusOr<RoundPlan> plan = planner->PlanRound(scene.request);
      wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      cpu_ms.push_back(ThreadCpuMs() - cpu_start);
      ++family_total[scene.family];
      nlohmann::json record = {{"family", scene.family},       {"seed", scene.seed},
                               {"ready", scene.ready_subtasks}, {"actions", scene.request.actions.size()},
                               {"wall_ms", wall_ms.back()},     {"cpu_ms", cpu_ms.back()}};
      if (plan.ok()) {
        ++successes;
        ++family_success[scene.family];
        duals += plan->round.actions.size() == 2;
        fallbacks += plan->single_arm_fallback;
        record["outcome"] = plan->round.actions.size() == 2 ? (plan->round.pipelined() ? "pipelined" : "dual")
                            : plan->single_arm_fallback      ? "single_fallback"
                                                             : "single";
        record["reason"] = plan->reason;
        record["duration_s"] = plan->trajectory.duration_s();
        durations_s.push_back(plan->trajectory.duration_s());
        record["rejected"] = plan->rejected_pairs;
      } else {
        record["outcome"] = "failed";
        record["error"] = plan.status().ToString();
      }
      records.push_back(std::move(record));
    }
  }
  const double n = static_cast<double>(scenes->size());
  state.counters["scenes"] = n;
  state.counters["median_ms"] = Percentile(wall_ms, 0.5);
  state.counters["p95_ms"] = Percentile(wall_ms, 0.95);
  state.counters["max_ms"] = Percentile(wall_ms, 1.0);
  state.counters["median_cpu_ms"] = Percentile(cpu_ms, 0.5);
  state.counters["p95_cpu_ms"] = Percentile(cpu_ms, 0.95);
  state.counters["median_trajectory_s"] = Percentile(durations_s, 0.5);
  state.counters["success_rate"] = successes / n;
  state.counters["dual_rate"] = duals / n;
  state.counters["fallback_rate"] = fallbacks / n;
  for (const auto& [family, total] : family_total) {
    state.counters[absl::StrCat("success_", family)] = static_cast<double>(family_success[family]) / total;
  }
  for (const nlohmann::json& record : records) {
    if (record["outcome"] == "failed") {
      std::fprintf(stderr, "padding %.3f m, %s seed %d: %s\n", padding_m, record["family"].get<std::string>().c_str(),
                   record["seed"].get<int>(), record["error"].get<std::string>().c_str());
    }
  }
  if (const char* path = std::getenv("EXS2D_MOTION_BENCH_JSON");
      path != nullptr && path[0] != '\0' && state.range(0) == 5) {
    nlohmann::json out = {{"median_ms", Percentile(wall_ms, 0.5)},
                          {"p95_ms", Percentile(wall_ms, 0.95)},
                          {"median_cpu_ms", Percentile(cpu_ms, 0.5)},
                          {"p95_cpu_ms", Percentile(cpu_ms, 0.95)},
                          {"success_rate", successes / n},
                          {"dual_rate", duals / n},
                          {"fallback_rate", fallbacks / n},
                          {"median_trajectory_s", Percentile(durations_s, 0.5)},
                          {"scenes", records}};
    std::ofstream(path) << out.dump(2) << "\n";
  }
}
BENCHMARK(BM_PlanRoundFamilies)->ArgName("padding_mm")->Arg(5)->Arg(0)->Arg(10)->Iterations(1)->Unit(
    benchmark::kMillisecond);

// Every round of the same 100 episodes, walked open loop (testing::NextFamilyRound: each planned action ends
// where the oracle puts it, a relay leg at its relay point), padding 5 mm. Counters: episodes_planned (every
// round planned to the end), rounds per episode, per-round median/p95 wall ms. Failures are printed with
// their round.
void BM_PlanEpisodesFamilies(benchmark::State& state) {
  RoundPlannerOptions options;
  options.joint.timeout_s = 0.5;
  auto env_int = [](const char* name, int fallback) {
    const char* value = std::getenv(name);
    return value != nullptr ? std::atoi(value) : fallback;
  };
  const int first_seed = env_int("EXS2D_WALK_FIRST_SEED", 1);
  const int episodes = env_int("EXS2D_WALK_EPISODES", 25);
  if (const char* mode = std::getenv("EXS2D_WALK_MODE"); mode != nullptr) {
    absl::StatusOr<AllocationMode> parsed = ParseAllocationMode(mode);
    if (!parsed.ok()) {
      state.SkipWithError(std::string(parsed.status().message()).c_str());
      return;
    }
    options.scheduler.mode = *parsed;
  }
  std::unique_ptr<RoundPlanner> planner = *RoundPlanner::Create(Cell(), options);
  absl::StatusOr<std::vector<testing::FamilyScene>> scenes =
      testing::MakeFamilyScenes(*planner, episodes, static_cast<uint64_t>(first_seed));
  if (!scenes.ok()) {
    state.SkipWithError(std::string(scenes.status().message()).c_str());
    return;
  }
  std::vector<double> wall_ms;
  int finished = 0, rounds = 0;
  for (auto _ : state) {
    wall_ms.clear();
    finished = rounds = 0;
    for (const testing::FamilyScene& first : *scenes) {
      absl::StatusOr<testing::FamilyScene> scene = first;
      const int max_rounds = 2 * static_cast<int>(first.request.subtasks.size());
      while (scene.ok() && !scene->finished() && scene->round < max_rounds) {
        const auto start = std::chrono::steady_clock::now();
        absl::StatusOr<RoundPlan> plan = planner->PlanRound(scene->request);
        wall_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        if (!plan.ok()) {
          std::fprintf(stderr, "episode %s seed %d round %d: %s\n", first.family.c_str(),
                       static_cast<int>(first.seed), scene->round, plan.status().ToString().c_str());
          break;
        }
        for (const UnplannableSubtask& subtask : plan->unplannable) {
          std::fprintf(stderr, "episode %s seed %d round %d: unplannable %s\n", first.family.c_str(),
                       static_cast<int>(first.seed), scene->round, subtask.reason.c_str());
        }
        if (!plan->unplannable.empty()) break;
        ++rounds;
        scene = testing::NextFamilyRound(*planner, *scene, *plan);
      }
      finished += scene.ok() && scene->finished();
    }
  }
  const double n = static_cast<double>(scenes->size());
  state.counters["episodes_planned"] = finished / n;
  state.counters["rounds_per_episode"] = rounds / n;
  state.counters["round_median_ms"] = Percentile(wall_ms, 0.5);
  state.counters["round_p95_ms"] = Percentile(wall_ms, 0.95);
}
BENCHMARK(BM_PlanEpisodesFamilies)->Iterations(1)->Unit(benchmark::kMillisecond);
#endif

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
    solved += arm.SolveIkInWorld(poses[i++ % poses.size()], arm.park_joints).ok();
  }
  state.counters["solved_rate"] =
      benchmark::Counter(static_cast<double>(solved), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_InverseKinematicsPerPose)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace exs2d::coordinator

BENCHMARK_MAIN();
