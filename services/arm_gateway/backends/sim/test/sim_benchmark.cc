// Speed of the simulation backend (numbers in README.md):
//  - BM_CaptureRgbd: one 640x480 RGB-D frame (render + read back + depth linearisation), target <= 60 ms.
//  - BM_ResetBlocks/N: rebuild the world with N blocks (MJCF generation + MuJoCo compile).
//  - BM_ResetToTask/F: generate family F's episode (seed varies) and rebuild the world with it.
//  - BM_PickPlaceRound: one Ravens-style pick-and-place round; counter sim_s_per_wall_s.
//  - BM_HoldRound/N: both arms holding, N blocks resting, 2 s simulated; counter sim_s_per_wall_s.
//  - BM_StopToRest/P: both arms sweep J1 and J2 at P% of J1's speed limit; an e-stop (LatchStop) comes at a
//    different simulated time each iteration. Counters (simulated time, max over iterations): stop_seen_ms
//    (request to the stop taking effect) and stop_to_rest_ms (the arms braking until every joint is slower
//    than physics.stop_rest_speed_rad_per_s). JSON: --benchmark_filter=StopToRest --benchmark_format=json.
//  Threads(2) variants run one world per thread (the per-thread rate is reported; x2 for the process).
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "services/arm_gateway/backends/sim/sim_task_episode.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

namespace exs2d::arm_gateway::sim {
namespace {

std::unique_ptr<SimWorld> MakeWorld() {
  auto config = testing::DefaultCellConfig();
  if (!config.ok()) return nullptr;
  auto world = SimWorld::Create(*config);
  return world.ok() ? *std::move(world) : nullptr;
}

std::vector<SimObjectSpec> Blocks(int n) {
  std::vector<SimObjectSpec> blocks;
  for (int i = 0; i < n; ++i) {
    blocks.push_back(testing::MakeBlock("block_" + std::to_string(i), 0.18 + 0.07 * (i % 5), -0.36 + 0.08 * (i / 5) * 2.0 + 0.0, 0.0));
  }
  return blocks;
}

void BM_CaptureRgbd(benchmark::State& state) {
  auto world = MakeWorld();
  if (!world || !world->Reset(Blocks(10), 1).ok() || !world->Capture().ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  for (auto _ : state) {
    auto frame = world->Capture();
    benchmark::DoNotOptimize(frame);
  }
}
BENCHMARK(BM_CaptureRgbd)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CaptureRgbd)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(2);

void BM_ResetBlocks(benchmark::State& state) {
  auto world = MakeWorld();
  const std::vector<SimObjectSpec> blocks = Blocks(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    if (!world->Reset(blocks, 1).ok()) state.SkipWithError("reset failed");
  }
}
BENCHMARK(BM_ResetBlocks)->Arg(0)->Arg(5)->Arg(15)->Unit(benchmark::kMillisecond);

void BM_ResetToTask(benchmark::State& state, const char* family) {
  auto world = MakeWorld();
  std::uint64_t seed = 0;
  for (auto _ : state) {
    auto episode =
        ResetWorldToTask(*world, family, seed++, tasks::Split::kTrain, tasks::kDefaultCellWorkspace);
    if (!episode.ok()) state.SkipWithError(std::string(episode.status().message()).c_str());
  }
}
BENCHMARK_CAPTURE(BM_ResetToTask, stack_blocks_in_zone, "stack-blocks-in-zone")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ResetToTask, blocks_in_bowls, "blocks-in-bowls")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ResetToTask, symmetric_letters, "symmetric-letters")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ResetToTask, assemble_kit, "assemble-kit")->Unit(benchmark::kMillisecond);

void BM_PickPlaceRound(benchmark::State& state) {
  auto config = testing::DefaultCellConfig();
  auto world = MakeWorld();
  auto plan = testing::MakePickPlace(*config, "left", testing::UprightJoints(), Eigen::Vector3d(0.30, 0.20, 0.04),
                                     Eigen::Vector3d(0.38, 0.30, 0.04));
  if (!world || !plan.ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  RoundCommand command;
  command.trajectories.push_back(plan->trajectory);
  command.suction_events = plan->suction;
  double simulated = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    if (!world->Reset({testing::MakeBlock("block", 0.30, 0.20, 0.0)}, 1).ok()) state.SkipWithError("reset failed");
    state.ResumeTiming();
    auto result = world->ExecuteRound(command);
    if (!result.ok()) state.SkipWithError("round failed");
    simulated += result->duration_s;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PickPlaceRound)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PickPlaceRound)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(2);

void BM_HoldRound(benchmark::State& state) {
  auto config = testing::DefaultCellConfig();
  config->physics.max_settle_time_s = 0.0;  // exactly the commanded 2 s
  auto world = SimWorld::Create(*config);
  if (!world.ok() || !(*world)->Reset(Blocks(static_cast<int>(state.range(0))), 1).ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  RoundCommand hold;
  hold.trajectories.push_back({"left", {{2.0, testing::UprightJoints()}}});
  double simulated = 0.0;
  for (auto _ : state) {
    auto result = (*world)->ExecuteRound(hold);
    if (!result.ok()) state.SkipWithError("round failed");
    simulated += result->duration_s;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HoldRound)->Arg(0)->Arg(15)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StopToRest(benchmark::State& state) {
  auto world = MakeWorld();
  if (!world) {
    state.SkipWithError("setup failed");
    return;
  }
  const double speed = 1.885 * static_cast<double>(state.range(0)) / 100.0;  // J1 limit: 108 deg/s
  RoundCommand command;
  for (const std::string arm : {"left", "right"}) {
    std::vector<double> goal = testing::UprightJoints();
    goal[0] += (arm == "left" ? 1.0 : -1.0) * speed * 1.5;
    goal[1] += 0.5 * speed * 1.5;
    command.trajectories.push_back({arm, {{0.001, testing::UprightJoints()}, {1.5, goal}}});
  }
  double worst_seen = 0.0;
  double worst_rest = 0.0;
  int iteration = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (!world->Reset({}, 1).ok()) state.SkipWithError("reset failed");
    world->ClearStopLatch();
    // Stop requests 0.40 .. 0.99 s into the sweep, at control-step-unaligned progress times.
    const double stop_at = 0.40 + 0.03 * (iteration++ % 20);
    double requested = -1.0;
    state.ResumeTiming();
    auto result = world->ExecuteRound(command, [&](const RoundProgress& p) {
      if (requested < 0.0 && p.round_time_s >= stop_at) {
        requested = p.round_time_s;
        world->LatchStop();
      }
    });
    if (!result.ok() || !result->stopped) {
      state.SkipWithError("the round did not stop");
      return;
    }
    worst_seen = std::max(worst_seen, result->duration_s - result->stop_to_rest_s - requested);
    worst_rest = std::max(worst_rest, result->stop_to_rest_s);
  }
  state.counters["stop_seen_ms"] = 1e3 * worst_seen;
  state.counters["stop_to_rest_ms"] = 1e3 * worst_rest;
}
BENCHMARK(BM_StopToRest)->Arg(50)->Arg(90)->Arg(100)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace exs2d::arm_gateway::sim

BENCHMARK_MAIN();
