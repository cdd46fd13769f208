// Token-accuracy bench of a subtask backend on the simulated task families (docs/architecture.md §5): generates episodes
// with the simulation task library (sim/tasks), feeds each episode's ground-truth scene
// description and instruction to the backend, compares the plan with the ground-truth DAG (token_accuracy.h)
// and writes the figures per family and per sequence length as JSON.
//
//   exs2d_subtask_token_accuracy_bench [--backend=rules|vlm] [--episodes_per_family=100] [--split=eval]
//       [--first_seed=10001] [--stack_order=largest_first|scene_order|nearest_first|farthest_first]
//       [--vlm_base_url=URL --vlm_model=NAME --vlm_timeout_s=60 --vlm_fallback]
//       [--paraphrase] [--output=token_accuracy.json]
//
// Seeds are first_seed, first_seed + 2, ... (Ravens' odd test seeds). No image is sent (the bench has no
// renderer), so a vlm backend is measured on the scene description alone. --paraphrase rewrites every
// instruction with paraphraser.h (same seed as the episode) before it reaches the backend.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"
#include "services/subtask_generator/backends/backend_factory.h"
#include "services/subtask_generator/eval/paraphraser.h"
#include "services/subtask_generator/eval/token_accuracy.h"

namespace exs2d::subtask {
namespace {

namespace tasks = ::exs2d::sim::tasks;
using nlohmann::json;

struct Options {
  std::string backend = "rules";
  int episodes_per_family = 100;
  std::string split = "eval";
  uint64_t first_seed = 10001;
  std::string stack_order = "largest_first";
  std::string vlm_base_url;
  std::string vlm_model;
  double vlm_timeout_s = 60.0;
  bool vlm_fallback = false;
  bool paraphrase = false;
  std::string output = "token_accuracy.json";
};

struct Tally {
  int episodes = 0;
  int failures = 0;
  long edits = 0;
  long truth_tokens = 0;
  double accuracy_sum = 0.0;
  int placements_exact = 0;
  int precedence_exact = 0;
  int fallbacks = 0;

  void Add(const PlanComparison& comparison, bool failed, bool fell_back) {
    ++episodes;
    failures += failed ? 1 : 0;
    fallbacks += fell_back ? 1 : 0;
    edits += failed ? comparison.truth_tokens : comparison.edits;
    truth_tokens += comparison.truth_tokens;
    accuracy_sum += failed ? 0.0 : comparison.token_accuracy;
    placements_exact += !failed && comparison.placements_exact ? 1 : 0;
    precedence_exact += !failed && comparison.precedence_exact ? 1 : 0;
  }

  json ToJson() const {
    const double n = std::max(1, episodes);
    return {{"episodes", episodes},
            {"token_accuracy_micro", truth_tokens == 0 ? 0.0 : 1.0 - static_cast<double>(edits) / truth_tokens},
            {"token_accuracy_macro", accuracy_sum / n},
            {"placements_exact_rate", placements_exact / n},
            {"precedence_exact_rate", precedence_exact / n},
            {"failures", failures},
            {"fallbacks", fallbacks},
            {"edits", edits},
            {"truth_tokens", truth_tokens}};
  }
};

bool ParseFlag(absl::string_view arg, absl::string_view name, std::string* value) {
  const std::string prefix = absl::StrCat("--", name, "=");
  if (!absl::StartsWith(arg, prefix)) return false;
  *value = std::string(arg.substr(prefix.size()));
  return true;
}

int Usage(const std::string& problem) {
  std::cerr << problem << "\nusage: exs2d_subtask_token_accuracy_bench [--backend=rules|vlm] [--episodes_per_family=N] "
               "[--split=train|eval] [--first_seed=S] [--stack_order=largest_first|scene_order|nearest_first|"
               "farthest_first] [--vlm_base_url=URL] [--vlm_model=NAME] [--vlm_timeout_s=T] [--vlm_fallback] "
               "[--paraphrase] [--output=FILE]\n";
  return 2;
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(q * static_cast<double>(values.size() - 1) + 0.5)];
}

int Run(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const absl::string_view arg = argv[i];
    std::string value;
    if (ParseFlag(arg, "backend", &options.backend) || ParseFlag(arg, "split", &options.split) ||
        ParseFlag(arg, "stack_order", &options.stack_order) || ParseFlag(arg, "vlm_base_url", &options.vlm_base_url) ||
        ParseFlag(arg, "vlm_model", &options.vlm_model) || ParseFlag(arg, "output", &options.output)) {
      continue;
    }
    if (ParseFlag(arg, "episodes_per_family", &value)) {
      if (!absl::SimpleAtoi(value, &options.episodes_per_family) || options.episodes_per_family < 1) {
        return Usage("--episodes_per_family must be a positive integer");
      }
    } else if (ParseFlag(arg, "first_seed", &value)) {
      if (!absl::SimpleAtoi(value, &options.first_seed)) return Usage("--first_seed must be an integer");
    } else if (ParseFlag(arg, "vlm_timeout_s", &value)) {
      if (!absl::SimpleAtod(value, &options.vlm_timeout_s) || options.vlm_timeout_s <= 0) {
        return Usage("--vlm_timeout_s must be positive");
      }
    } else if (arg == "--vlm_fallback") {
      options.vlm_fallback = true;
    } else if (arg == "--paraphrase") {
      options.paraphrase = true;
    } else {
      return Usage(absl::StrCat("unknown argument ", arg));
    }
  }
  const auto split = tasks::ParseSplit(options.split);
  if (!split.ok()) return Usage(std::string(split.status().message()));

  SubtaskGeneratorConfig config;
  config.backend = options.backend;
  const auto stack_order = ParseStackOrder(options.stack_order);
  if (!stack_order.ok()) return Usage(std::string(stack_order.status().message()));
  config.rules.stack_order = *stack_order;
  if (!options.vlm_base_url.empty()) config.vlm.base_url = options.vlm_base_url;
  if (!options.vlm_model.empty()) config.vlm.model = options.vlm_model;
  config.vlm.request_timeout_s = options.vlm_timeout_s;
  config.vlm.fallback_to_rules = options.vlm_fallback;
  auto backend = CreateSubtaskBackend(config);
  if (!backend.ok()) {
    std::cerr << "cannot create backend: " << backend.status() << "\n";
    return 1;
  }

  Tally overall;
  std::map<std::string, Tally> by_family;
  std::map<int, Tally> by_length;
  std::map<std::string, std::map<int, Tally>> by_family_length;
  std::map<std::string, Tally> by_template;  // "family/template index": phrasing coverage.
  std::vector<double> latencies_ms;
  json failures = json::array();
  json mismatches = json::array();
  for (const std::string& family_name : tasks::TaskFamilyNames()) {
    for (int i = 0; i < options.episodes_per_family; ++i) {
      tasks::GenerateOptions generate;
      generate.seed = options.first_seed + 2 * static_cast<uint64_t>(i);
      generate.split = *split;
      auto episode = tasks::GenerateEpisode(family_name, generate);
      if (!episode.ok()) {
        std::cerr << family_name << " seed " << generate.seed << ": " << episode.status() << "\n";
        return 1;
      }
      const domain::SceneDescription scene = tasks::DescribeScene(*episode);
      const std::string instruction =
          options.paraphrase ? Paraphrase(episode->instruction, generate.seed) : episode->instruction;
      const absl::Time start = absl::Now();
      auto plan = (*backend)->GenerateSubtasks(EncodedImage{}, scene, instruction,
                                               absl::Now() + absl::Seconds(options.vlm_timeout_s * 4));
      latencies_ms.push_back(absl::ToDoubleMilliseconds(absl::Now() - start));
      const bool failed = !plan.ok();
      const PlanComparison comparison =
          ComparePlans(failed ? std::vector<domain::Subtask>{} : plan->subtasks, episode->subtasks);
      const bool fell_back = !failed && !plan->fallback_reason.empty();
      const int length = static_cast<int>(episode->subtasks.size());
      overall.Add(comparison, failed, fell_back);
      by_family[family_name].Add(comparison, failed, fell_back);
      by_length[length].Add(comparison, failed, fell_back);
      by_family_length[family_name][length].Add(comparison, failed, fell_back);
      by_template[absl::StrCat(family_name, "/", episode->instruction_template)].Add(comparison, failed, fell_back);
      if (failed) {
        failures.push_back({{"family", family_name},
                            {"seed", generate.seed},
                            {"instruction", instruction},
                            {"error", plan.status().ToString()}});
      } else if (comparison.edits > 0 && mismatches.size() < 20) {
        json truth = json::array();
        json generated = json::array();
        for (const domain::Subtask& subtask : episode->subtasks) truth.push_back(subtask.text);
        for (const domain::Subtask& subtask : plan->subtasks) generated.push_back(subtask.text);
        mismatches.push_back({{"family", family_name},
                              {"seed", generate.seed},
                              {"instruction", instruction},
                              {"token_accuracy", comparison.token_accuracy},
                              {"truth", truth},
                              {"generated", generated}});
      }
    }
  }

  json report = {{"backend", options.backend},
                 {"split", options.split},
                 {"episodes_per_family", options.episodes_per_family},
                 {"first_seed", options.first_seed},
                 {"stack_order", options.stack_order},
                 {"paraphrase", options.paraphrase},
                 {"ground_truth", "sim/tasks (TaskFamily::Generate, DescribeScene)"},
                 {"metric", "word-level Levenshtein over subtask texts in canonical precedence order; "
                            "accuracy = 1 - edits / truth tokens (token_accuracy.h)"},
                 {"overall", overall.ToJson()},
                 {"latency_ms", {{"p50", Percentile(latencies_ms, 0.5)}, {"p99", Percentile(latencies_ms, 0.99)}}}};
  for (const auto& [name, tally] : by_family) {
    report["by_family"][name] = tally.ToJson();
    for (const auto& [length, per_length] : by_family_length[name]) {
      report["by_family"][name]["by_length"][std::to_string(length)] = per_length.ToJson();
    }
  }
  for (const auto& [length, tally] : by_length) report["by_length"][std::to_string(length)] = tally.ToJson();
  for (const auto& [name, tally] : by_template) report["by_template"][name] = tally.ToJson();
  report["failures"] = failures;
  report["mismatches"] = mismatches;

  std::ofstream out(options.output);
  if (!out) {
    std::cerr << "cannot write " << options.output << "\n";
    return 1;
  }
  out << report.dump(2) << "\n";
  std::cout << "backend " << options.backend << ", " << overall.episodes << " episodes (" << options.split
            << "): token accuracy " << report["overall"]["token_accuracy_micro"].get<double>() * 100.0 << "% micro, "
            << report["overall"]["token_accuracy_macro"].get<double>() * 100.0 << "% macro; failures "
            << overall.failures << "\n";
  for (const auto& [name, tally] : by_family) {
    std::cout << "  " << name << ": " << report["by_family"][name]["token_accuracy_micro"].get<double>() * 100.0
              << "% (" << tally.episodes << " episodes, " << tally.failures << " failures)\n";
  }
  std::cout << "wrote " << options.output << "\n";
  return 0;
}

}  // namespace
}  // namespace exs2d::subtask

int main(int argc, char** argv) { return exs2d::subtask::Run(argc, argv); }
