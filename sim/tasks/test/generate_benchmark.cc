// Cost of generating and scoring an episode per family, and how often the default workspace forces reduced
// counts (counter "reduced", fraction of episodes).
#include <benchmark/benchmark.h>

#include <string>

#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/oracle.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::sim::tasks {
namespace {

void BM_Generate(benchmark::State& state, const std::string& name) {
  auto family = CreateTaskFamily(name);
  if (!family.ok()) {
    state.SkipWithError("unknown family");
    return;
  }
  uint64_t seed = 0;
  int reduced = 0;
  int objects = 0;
  for (auto _ : state) {
    GenerateOptions options;
    options.seed = seed++;
    auto episode = (*family)->Generate(options);
    if (!episode.ok()) {
      state.SkipWithError("generation failed");
      return;
    }
    reduced += episode->notes.empty() ? 0 : 1;
    objects += static_cast<int>(episode->objects.size());
    benchmark::DoNotOptimize(episode);
  }
  state.counters["reduced"] = benchmark::Counter(reduced, benchmark::Counter::kAvgIterations);
  state.counters["objects"] = benchmark::Counter(objects, benchmark::Counter::kAvgIterations);
}

void BM_EvaluateOracleGoal(benchmark::State& state, const std::string& name) {
  auto family = CreateTaskFamily(name);
  GenerateOptions options;
  options.seed = 1;
  auto episode = (*family)->Generate(options);
  auto actions = OracleActions(*episode);
  ObjectPoseMap poses = InitialPoses(*episode);
  for (const OracleAction& action : *actions) {
    poses[action.object_id] = PoseFromSe2(action.object_place_pose, action.object_place_z_m);
  }
  for (auto _ : state) benchmark::DoNotOptimize(EvaluateEpisode(*episode, poses));
}

BENCHMARK_CAPTURE(BM_Generate, stack_blocks_in_zone, std::string("stack-blocks-in-zone"));
BENCHMARK_CAPTURE(BM_Generate, blocks_in_bowls, std::string("blocks-in-bowls"));
BENCHMARK_CAPTURE(BM_Generate, symmetric_letters, std::string("symmetric-letters"));
BENCHMARK_CAPTURE(BM_Generate, assemble_kit, std::string("assemble-kit"));
BENCHMARK_CAPTURE(BM_EvaluateOracleGoal, stack_blocks_in_zone, std::string("stack-blocks-in-zone"));
BENCHMARK_CAPTURE(BM_EvaluateOracleGoal, blocks_in_bowls, std::string("blocks-in-bowls"));
BENCHMARK_CAPTURE(BM_EvaluateOracleGoal, symmetric_letters, std::string("symmetric-letters"));
BENCHMARK_CAPTURE(BM_EvaluateOracleGoal, assemble_kit, std::string("assemble-kit"));

}  // namespace
}  // namespace exs2d::sim::tasks

BENCHMARK_MAIN();
