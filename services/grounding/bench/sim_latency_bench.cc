// DescribeScene latency of the classical backend on the arm gateway's MuJoCo renders (the frames the closed
// loop grounds on), per task family: seeds 1000..1000+N-1 of the eval split, each frame described `reps`
// times with the scene cache off, so every call parses (heightmap, colour classes, connected regions, shape
// matching). Prints the p50 and the minimum per family. One thread; OpenCV keeps its own thread pool.
//
// Usage (from the repo root, or with EXS2D_SOURCE_DIR set): exs2d_grounding_sim_latency [seeds] [reps]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "absl/time/clock.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/test/sim_scene.h"

namespace exs2d::grounding {
namespace {

int Run(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 3;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 8;
  if (seeds < 1 || reps < 1) {
    std::fprintf(stderr, "usage: exs2d_grounding_sim_latency [seeds >= 1] [reps >= 1]\n");
    return 1;
  }
  absl::StatusOr<std::unique_ptr<testing::SimScene>> scene = testing::SimScene::Create();
  if (!scene.ok()) {
    std::fprintf(stderr, "%s\n", scene.status().ToString().c_str());
    return 1;
  }
  ClassicalConfig config;
  config.scene_cache_capacity = 0;
  std::unique_ptr<ClassicalGrounder> grounder = ClassicalGrounder::Create(config).value();
  for (const char* family :
       {"stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters", "assemble-kit"}) {
    std::vector<double> ms;
    for (int seed = 1000; seed < 1000 + seeds; ++seed) {
      if (!(*scene)->Reset(family, seed, sim::tasks::Split::kEval).ok()) return 1;
      absl::StatusOr<Observation> observation = (*scene)->Capture();
      if (!observation.ok()) return 1;
      for (int i = 0; i < reps; ++i) {
        const absl::Time start = absl::Now();
        if (!grounder->DescribeScene(*observation, (*scene)->workspace(), absl::InfiniteFuture()).ok())
          return 1;
        ms.push_back(absl::ToDoubleMilliseconds(absl::Now() - start));
      }
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%-22s DescribeScene p50 %6.2f ms  min %6.2f ms  (%zu calls)\n", family, ms[ms.size() / 2],
                ms[0], ms.size());
  }
  return 0;
}

}  // namespace
}  // namespace exs2d::grounding

int main(int argc, char** argv) { return exs2d::grounding::Run(argc, argv); }
