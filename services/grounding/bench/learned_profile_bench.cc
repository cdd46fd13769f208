// Where one GroundSubtask of the learned backend spends its time (issue 14's GroundSubtask p50 <= 50 ms):
// the wall time of every stage of LearnedGrounder::GroundSubtaskTimed (the code path GroundSubtask runs) —
// detection, scene parse, input stack, half-resolution masks, pick forward and argmax, place forward and
// argmax, rotation crops, rotation forward and argmax, place shift, the refinement's segment and second
// pass, conversions — on committed evaluation observations (backends/learned/testdata/eval-sample: 19
// steps, one eval-split episode per family, the cell camera's renders).
//
// Each step is described first (DescribeScene, untimed: the closed loop describes every frame before it
// grounds on it, so the detection stage's scene cache is warm as in service), then grounded --repeats
// times. Output: JSON (per-stage p50 and mean over every call, the total's p50 / p90, every step's
// decision, the machine's 1-minute load average before and after, the process CPU time per call) to --out
// and a table on stdout.
//
// Usage (from the repository root): exs2d_grounding_learned_profile [--model FILE] [--demos DIR]
//     [--repeats N] [--threads T] [--mask_mode adaptive|fixed|none] [--out FILE] [--decisions_out FILE]
//     [--torch_profile FILE]   (libtorch's per-operator trace of the run, Chrome trace JSON)
// A step the backend refuses (mask mode none: untaught words) is recorded with its status code, not timed.
// Exit status 0, or 1 on a bad flag, an unreadable model or dataset, or when every step is refused.
#include <torch/csrc/autograd/profiler_legacy.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/demos/demo_dataset.h"
#include "common/geometry/angles.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/object_query.h"

namespace exs2d::grounding {
namespace {

struct Options {
  std::string model = "services/grounding/backends/learned/weights/exs2d_learned.pt";
  std::string demos = "services/grounding/backends/learned/testdata/eval-sample";
  int repeats = 5;
  int threads = 1;
  MaskMode mask_mode = MaskMode::kAdaptive;
  std::string out = "out/learned_profile.json";
  std::string
      decisions_out;  // Also the decisions alone (learned/testdata/eval-sample-decisions.json's format).
  std::string torch_profile;  // libtorch's operator profile of the timed calls (Chrome trace JSON).
};

double LoadAverage1Min() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

// What one GroundSubtask chose: pick and place xy (m, world), the turn bin (place yaw - pick yaw in steps of
// 2π/R), whether refinement was used, the picked object's id; or the status code it was refused with.
nlohmann::json DecisionJson(const std::string& episode, int step,
                            const absl::StatusOr<GroundingResult>& result, int rotations) {
  nlohmann::json d = {{"episode", episode}, {"step", step}};
  if (!result.ok()) {
    d["error"] = absl::StatusCodeToString(result.status().code());
    return d;
  }
  const double bin = 2.0 * M_PI / rotations;
  const long turn =
      std::lround(geometry::WrapAngle(result->place.yaw_rad - result->pick.yaw_rad, 2.0 * M_PI) / bin);
  d["pick_xy_m"] = {result->pick.position_m.x(), result->pick.position_m.y()};
  d["place_xy_m"] = {result->place.position_m.x(), result->place.position_m.y()};
  d["turn_bin"] = (turn % rotations + rotations) % rotations;
  d["refined"] = result->refined;
  d["pick_object_id"] = result->pick_object_id;
  return d;
}

// CPU time of the whole process (every intra-op thread), ms: on a shared machine it moves far less with
// the load than wall time does, so it is the figure to compare two builds by.
double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5)];
}

bool ParseFlags(int argc, char** argv, Options& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::cerr << "flag " << flag << " needs a value\n";
      return false;
    }
    const std::string value = argv[++i];
    if (flag == "--model") {
      options.model = value;
    } else if (flag == "--demos") {
      options.demos = value;
    } else if (flag == "--repeats") {
      options.repeats = std::atoi(value.c_str());
    } else if (flag == "--threads") {
      options.threads = std::atoi(value.c_str());
    } else if (flag == "--mask_mode") {
      absl::StatusOr<MaskMode> mode = ParseMaskMode(value);
      if (!mode.ok()) {
        std::cerr << "--mask_mode: " << mode.status() << "\n";
        return false;
      }
      options.mask_mode = *mode;
    } else if (flag == "--out") {
      options.out = value;
    } else if (flag == "--torch_profile") {
      options.torch_profile = value;
    } else if (flag == "--decisions_out") {
      options.decisions_out = value;
    } else {
      std::cerr << "unknown flag " << flag << "\n";
      return false;
    }
  }
  if (options.repeats < 1 || options.repeats > 1000) {
    std::cerr << "--repeats must be in 1..1000\n";
    return false;
  }
  return true;
}

int Run(int argc, char** argv) {
  Options options;
  if (!ParseFlags(argc, argv, options)) return 1;
  learned::LearnedConfig config;
  config.model_path = options.model;
  config.threads = options.threads;
  absl::StatusOr<std::unique_ptr<learned::LearnedGrounder>> grounder =
      learned::LearnedGrounder::Create(config);
  if (!grounder.ok()) {
    std::cerr << grounder.status() << "\n";
    return 1;
  }
  absl::StatusOr<demos::DemoDataset> dataset = demos::DemoDataset::Open(options.demos);
  if (!dataset.ok()) {
    std::cerr << dataset.status() << "\n";
    return 1;
  }
  const double load_before = LoadAverage1Min();
  const int rotations = (*grounder)->model().network->shape().rotations;
  int refused = 0;
  std::vector<double> totals;
  std::vector<double> cpu_totals;  // Process CPU time of each call.
  std::vector<std::string> stage_order;
  std::map<std::string, std::vector<double>> stage_ms;  // Per call where the stage ran.
  nlohmann::json decisions = nlohmann::json::array();
  const auto start = std::chrono::steady_clock::now();
  // Every libtorch operator of the run with its CPU time, written when the run ends (--torch_profile).
  std::unique_ptr<torch::autograd::profiler::RecordProfile> torch_profile;
  if (!options.torch_profile.empty()) {
    torch_profile = std::make_unique<torch::autograd::profiler::RecordProfile>(options.torch_profile);
  }
  for (size_t e = 0; e < dataset->episodes().size(); ++e) {
    absl::StatusOr<demos::DemoEpisode> episode = dataset->ReadEpisode(e);
    if (!episode.ok()) {
      std::cerr << episode.status() << "\n";
      return 1;
    }
    const demos::WorkspaceBounds& w = episode->header.workspace;
    for (const demos::DemoStep& step : episode->steps) {
      GroundSubtaskRequest request;
      absl::StatusOr<Observation> observation = ObservationFromDecoded(step.observation, "observation");
      if (!observation.ok()) {
        std::cerr << observation.status() << "\n";
        return 1;
      }
      request.observation = *observation;
      request.workspace = w;
      request.subtask = step.subtask;
      request.subtask.pick.object_id.clear();
      request.subtask.target.object_id.clear();
      request.instruction = episode->header.instruction;
      request.mask_mode = options.mask_mode;
      if (absl::StatusOr<SceneResult> described =
              (*grounder)->DescribeScene(request.observation, request.workspace, absl::InfiniteFuture());
          !described.ok()) {
        std::cerr << episode->header.id << " step " << step.index << ": " << described.status() << "\n";
        return 1;
      }
      for (int r = 0; r < options.repeats; ++r) {
        learned::StageTimings timings;
        const double cpu_start = ProcessCpuMs();
        const auto call_start = std::chrono::steady_clock::now();
        absl::StatusOr<GroundingResult> result = (*grounder)->GroundSubtaskTimed(request, &timings);
        const double call_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - call_start).count();
        const double call_cpu_ms = ProcessCpuMs() - cpu_start;
        if (r == 0) decisions.push_back(DecisionJson(episode->header.id, step.index, result, rotations));
        if (!result.ok()) {
          // A refusal is a decision too (mask mode none refuses untaught words); it is not timed.
          ++refused;
          break;
        }
        totals.push_back(call_ms);
        cpu_totals.push_back(call_cpu_ms);
        std::map<std::string, double> call;
        for (const auto& [stage, ms] : timings.stages_ms) {
          if (call.count(stage) == 0 && stage_ms.count(stage) == 0) stage_order.push_back(stage);
          call[stage] += ms;
        }
        for (const auto& [stage, ms] : call) stage_ms[stage].push_back(ms);
      }
    }
  }
  torch_profile.reset();  // Writes the trace.
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double load_after = LoadAverage1Min();

  double mean_total = 0.0;
  for (double t : totals) mean_total += t;
  mean_total /= static_cast<double>(totals.size());
  nlohmann::json stages = nlohmann::json::array();
  std::printf("%-28s %6s %9s %9s %7s\n", "stage", "runs", "p50 ms", "mean ms", "share");
  for (const std::string& stage : stage_order) {
    const std::vector<double>& v = stage_ms[stage];
    double sum = 0.0;
    for (double t : v) sum += t;
    // Mean over every call (a stage that ran in some calls only counts 0 in the others).
    const double mean_per_call = sum / static_cast<double>(totals.size());
    stages.push_back({{"stage", stage},
                      {"runs", v.size()},
                      {"p50_ms", Percentile(v, 0.5)},
                      {"mean_ms_per_call", mean_per_call},
                      {"share_of_mean_total", mean_per_call / mean_total}});
    std::printf("%-28s %6zu %9.2f %9.2f %6.1f%%\n", stage.c_str(), v.size(), Percentile(v, 0.5),
                mean_per_call, 100.0 * mean_per_call / mean_total);
  }
  if (totals.empty()) {
    std::cerr << "every call was refused\n";
    return 1;
  }
  std::printf(
      "GroundSubtask: %zu calls (%d steps refused), p50 %.2f ms, p90 %.2f ms, mean %.2f ms; CPU p50 "
      "%.2f ms; %d intra-op threads; load average %.2f -> %.2f; %.1f s\n",
      totals.size(), refused, Percentile(totals, 0.5), Percentile(totals, 0.9), mean_total,
      Percentile(cpu_totals, 0.5), options.threads, load_before, load_after, seconds);

  nlohmann::json report = {
      {"backend", "learned"},
      {"model", options.model},
      {"observations", options.demos},
      {"mask_mode", std::string(MaskModeName(options.mask_mode))},
      {"threads", options.threads},
      {"repeats", options.repeats},
      {"calls", totals.size()},
      {"refused_steps", refused},
      {"ground_subtask_ms",
       {{"p50", Percentile(totals, 0.5)}, {"p90", Percentile(totals, 0.9)}, {"mean", mean_total}}},
      {"ground_subtask_cpu_ms", {{"p50", Percentile(cpu_totals, 0.5)}, {"p90", Percentile(cpu_totals, 0.9)}}},
      {"stages", stages},
      {"decisions", decisions},
      {"load_average_1min", {{"before", load_before}, {"after", load_after}}},
      {"wall_time_s", seconds}};
  std::ofstream out(options.out);
  if (!out) {
    std::cerr << "cannot write " << options.out << "\n";
    return 1;
  }
  out << report.dump(2) << "\n";
  std::printf("wrote %s\n", options.out.c_str());
  if (!options.decisions_out.empty()) {
    std::ofstream decisions_file(options.decisions_out);
    decisions_file << nlohmann::json({{"model", options.model},
                                      {"mask_mode", std::string(MaskModeName(options.mask_mode))},
                                      {"decisions", decisions}})
                          .dump(1)
                   << "\n";
    if (!decisions_file) {
      std::cerr << "cannot write " << options.decisions_out << "\n";
      return 1;
    }
    std::printf("wrote %s\n", options.decisions_out.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace exs2d::grounding

int main(int argc, char** argv) { return exs2d::grounding::Run(argc, argv); }
