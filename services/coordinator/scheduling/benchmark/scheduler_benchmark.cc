// Speed of kOptimal (the target is <= 5 ms for 15 subtasks) and of paper_greedy, on several DAG shapes:
// independent (family b-d), one chain (family a), two chains, a layered DAG, a random sparse DAG, and a
// random sparse DAG of simultaneity groups (s0+s1, s2+s3, ...: each pair must share a round).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

enum Shape { kIndependent = 0, kChain, kTwoChains, kLayered, kRandomSparse, kGroups };

SchedulingProblem MakeProblem(Shape shape, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SchedulingProblem problem;
  problem.arms = {{"left", Eigen::Vector3d(0.3, 0.25, 0.3), Eigen::Vector3d(0, 0.25, 0)},
                  {"right", Eigen::Vector3d(0.3, -0.25, 0.3), Eigen::Vector3d(0, -0.25, 0)}};
  for (int i = 0; i < n; ++i) {
    SchedulingTask task;
    task.id = absl::StrCat("s", i);
    switch (shape) {
      case kIndependent:
        break;
      case kChain:
        if (i > 0) task.predecessors.push_back(absl::StrCat("s", i - 1));
        break;
      case kTwoChains:
        if (i > 1) task.predecessors.push_back(absl::StrCat("s", i - 2));
        break;
      case kLayered:  // Layers of 3, every task depends on every task of the previous layer.
        for (int p = (i / 3 - 1) * 3; p >= 0 && p < (i / 3) * 3; ++p)
          task.predecessors.push_back(absl::StrCat("s", p));
        break;
      case kRandomSparse:
        for (int p = 0; p < i; ++p) {
          if (unit(rng) < 0.12) task.predecessors.push_back(absl::StrCat("s", p));
        }
        break;
      case kGroups:  // Pairs (2k, 2k+1) are groups (an odd last task is alone); edges only to earlier pairs.
        if (i / 2 * 2 + 1 < n) task.simultaneity_group = absl::StrCat("g", i / 2);
        for (int p = 0; p < i / 2 * 2; ++p) {
          if (unit(rng) < 0.12) task.predecessors.push_back(absl::StrCat("s", p));
        }
        break;
    }
    task.pick_position_m = Eigen::Vector3d(0.14 + 0.35 * unit(rng), -0.45 + 0.9 * unit(rng), 0.02);
    task.place_position_m = Eigen::Vector3d(0.14 + 0.35 * unit(rng), -0.45 + 0.9 * unit(rng), 0.02);
    const double y = task.pick_position_m.y();
    task.reachable_by_arm = {y > -0.2, y < 0.2};
    if (!task.simultaneity_group.empty()) task.reachable_by_arm = {true, true};
    problem.tasks.push_back(task);
  }
  // A quarter of the pairs are infeasible (a stand-in for the motion planner's verdict); a group is always
  // feasible one way round.
  problem.pair_feasible = [](const PairAssignment& pair) {
    const int a = std::stoi(pair.first.subtask_id.substr(1));
    const int b = std::stoi(pair.second.subtask_id.substr(1));
    if (a / 2 == b / 2 && a < b) return true;
    return std::hash<std::string>()(pair.first.subtask_id + pair.second.subtask_id) % 4 != 0;
  };
  return problem;
}

void BM_Plan(benchmark::State& state, AllocationMode mode) {
  const Shape shape = static_cast<Shape>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  std::vector<SchedulingProblem> problems;
  for (uint32_t seed = 1; seed <= 8; ++seed) problems.push_back(MakeProblem(shape, n, seed));
  SchedulerOptions options;
  options.mode = mode;
  size_t i = 0;
  int64_t rounds = 0;
  int64_t proven = 0;
  for (auto _ : state) {
    absl::StatusOr<Schedule> schedule = PlanSchedule(problems[i++ % problems.size()], options);
    if (!schedule.ok()) {
      state.SkipWithError(std::string(schedule.status().message()).c_str());
      break;
    }
    rounds += static_cast<int64_t>(schedule->rounds.size());
    proven += schedule->cost_optimal ? 1 : 0;
    benchmark::DoNotOptimize(schedule);
  }
  state.counters["rounds"] =
      benchmark::Counter(static_cast<double>(rounds), benchmark::Counter::kAvgIterations);
  state.counters["cost_proven"] =
      benchmark::Counter(static_cast<double>(proven), benchmark::Counter::kAvgIterations);
}

void Shapes(benchmark::internal::Benchmark* benchmark) {
  for (int shape = kIndependent; shape <= kGroups; ++shape) {
    for (int n : {8, 15}) benchmark->Args({shape, n});
  }
  benchmark->ArgNames({"shape", "n"})->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_Plan, optimal, AllocationMode::kOptimal)->Apply(Shapes);
BENCHMARK_CAPTURE(BM_Plan, paper_greedy, AllocationMode::kPaperGreedy)->Apply(Shapes);

}  // namespace
}  // namespace exs2d::coordinator

BENCHMARK_MAIN();
