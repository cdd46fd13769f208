// exs2d_subtask_phrasing_eval: runs a subtask backend over the phrasing evaluation set (eval/phrasings/) and
// reports exact-DAG accuracy and token accuracy per category and family, as JSON (--output) and as the
// Markdown table of the generator README (stdout). --dump_scene=family:split:seed prints a scene's objects
// as JSON (what eval/phrasings/make_phrasings.py reads to write the expected DAGs).
//
//   build/bin/exs2d_subtask_phrasing_eval --phrasings=services/subtask_generator/eval/phrasings/phrasings.jsonl
//
// Exit status: 0 on success (whatever the accuracy), 1 on a bad set or flag, 2 when --fail_below is given and
// the overall exact rate is lower.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "services/subtask_generator/backends/backend_factory.h"
#include "services/subtask_generator/eval/phrasing_set.h"

namespace exs2d::subtask {
namespace {

using Json = nlohmann::json;

int Usage(const std::string& problem) {
  std::cerr << problem
            << "\nusage: exs2d_subtask_phrasing_eval [--phrasings=FILE] [--output=FILE] [--fail_below=RATE] "
               "[--verbose] | --dump_scene=FAMILY:SPLIT:SEED\n";
  return 1;
}

Json ScoreJson(const CategoryScore& score) {
  return {{"cases", score.cases},
          {"exact", score.exact},
          {"exact_rate", score.ExactRate()},
          {"edits", score.edits},
          {"truth_tokens", score.truth_tokens},
          {"token_accuracy", score.TokenAccuracy()}};
}

int DumpScene(const std::string& spec) {
  const std::vector<std::string> parts = absl::StrSplit(spec, ':');
  uint64_t seed = 0;
  if (parts.size() != 3 || !absl::SimpleAtoi(parts[2], &seed)) return Usage("--dump_scene=FAMILY:SPLIT:SEED");
  PhrasingCase phrasing_case;
  phrasing_case.family = parts[0];
  phrasing_case.split = parts[1];
  phrasing_case.seed = seed;
  absl::StatusOr<domain::SceneDescription> scene = PhrasingScene(phrasing_case);
  if (!scene.ok()) return Usage(scene.status().ToString());
  Json objects = Json::array();
  for (const domain::SceneObject& object : scene->objects) {
    objects.push_back({{"id", object.id},
                       {"category", std::string(domain::CategoryName(object.category))},
                       {"color", object.color},
                       {"label", object.label},
                       {"x", object.pose.x_m},
                       {"y", object.pose.y_m},
                       {"size_x", object.size_x_m},
                       {"size_y", object.size_y_m}});
  }
  std::cout << Json{{"family", parts[0]}, {"split", parts[1]}, {"seed", seed}, {"objects", objects}}.dump()
            << "\n";
  return 0;
}

int Run(int argc, char** argv) {
  std::string phrasings = "services/subtask_generator/eval/phrasings/phrasings.jsonl";
  std::string output;
  double fail_below = -1.0;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (absl::StartsWith(arg, "--phrasings=")) {
      phrasings = arg.substr(12);
    } else if (absl::StartsWith(arg, "--output=")) {
      output = arg.substr(9);
    } else if (absl::StartsWith(arg, "--fail_below=")) {
      if (!absl::SimpleAtod(arg.substr(13), &fail_below)) return Usage("--fail_below needs a number");
    } else if (arg == "--verbose") {
      verbose = true;
    } else if (absl::StartsWith(arg, "--dump_scene=")) {
      return DumpScene(arg.substr(13));
    } else {
      return Usage(absl::StrCat("unknown flag ", arg));
    }
  }
  absl::StatusOr<std::vector<PhrasingCase>> cases = LoadPhrasingSet(phrasings);
  if (!cases.ok()) return Usage(cases.status().ToString());
  absl::StatusOr<std::unique_ptr<SubtaskBackend>> backend = CreateSubtaskBackend(SubtaskGeneratorConfig{});
  if (!backend.ok()) return Usage(backend.status().ToString());
  absl::StatusOr<PhrasingReport> report = EvaluatePhrasingSet(**backend, *cases);
  if (!report.ok()) return Usage(report.status().ToString());

  std::cout << "| category | cases | exact DAG | token accuracy |\n|---|---:|---:|---:|\n";
  for (const auto& [category, score] : report->by_category) {
    std::cout << absl::StrFormat("| %s | %d | %.1f %% (%d) | %.1f %% |\n", category, score.cases,
                                 100.0 * score.ExactRate(), score.exact, 100.0 * score.TokenAccuracy());
  }
  for (const auto& [family, score] : report->by_family) {
    std::cout << absl::StrFormat("| family %s | %d | %.1f %% (%d) | %.1f %% |\n", family, score.cases,
                                 100.0 * score.ExactRate(), score.exact, 100.0 * score.TokenAccuracy());
  }
  std::cout << absl::StrFormat("| **all** | %d | **%.1f %%** (%d) | **%.1f %%** |\n", report->overall.cases,
                               100.0 * report->overall.ExactRate(), report->overall.exact,
                               100.0 * report->overall.TokenAccuracy());
  Json failures = Json::array();
  for (size_t i = 0; i < report->results.size(); ++i) {
    const CaseResult& result = report->results[i];
    if (result.exact) continue;
    failures.push_back({{"id", result.id},
                        {"instruction", (*cases)[i].instruction},
                        {"known_gap", (*cases)[i].known_gap},
                        {"detail", result.detail}});
    if (verbose) std::cout << result.id << " \"" << (*cases)[i].instruction << "\": " << result.detail << "\n";
  }
  if (!output.empty()) {
    Json json;
    json["phrasings"] = phrasings;
    json["backend"] = "rules";
    json["overall"] = ScoreJson(report->overall);
    for (const auto& [category, score] : report->by_category) json["by_category"][category] = ScoreJson(score);
    for (const auto& [family, score] : report->by_family) json["by_family"][family] = ScoreJson(score);
    json["failures"] = failures;
    std::ofstream(output) << json.dump(2) << "\n";
  }
  if (fail_below >= 0.0 && report->overall.ExactRate() < fail_below) return 2;
  return 0;
}

}  // namespace
}  // namespace exs2d::subtask

int main(int argc, char** argv) { return exs2d::subtask::Run(argc, argv); }
