#include "services/subtask_generator/eval/phrasing_set.h"

#include <algorithm>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/ascii.h"
#include "absl/time/time.h"
#include "common/status/status_macros.h"
#include "services/subtask_generator/eval/token_accuracy.h"
#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::subtask {
namespace {

namespace tasks = ::exs2d::sim::tasks;
using Json = nlohmann::json;

absl::StatusOr<absl::StatusCode> ParseCode(const std::string& name) {
  for (absl::StatusCode code : {absl::StatusCode::kInvalidArgument, absl::StatusCode::kFailedPrecondition,
                                absl::StatusCode::kNotFound}) {
    if (absl::StatusCodeToString(code) == name) return code;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("\"", name, "\" is not one of INVALID_ARGUMENT, FAILED_PRECONDITION, NOT_FOUND"));
}

absl::StatusOr<std::string> StringField(const Json& json, const char* key, const std::string& where) {
  if (!json.contains(key) || !json.at(key).is_string() || json.at(key).get<std::string>().empty()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ".", key, ": required non-empty string"));
  }
  return json.at(key).get<std::string>();
}

absl::StatusOr<PhrasingCase> CaseFromJson(const Json& json, const std::string& where) {
  if (!json.is_object()) return absl::InvalidArgumentError(absl::StrCat(where, ": not a JSON object"));
  PhrasingCase out;
  ASSIGN_OR_RETURN(out.id, StringField(json, "id", where));
  ASSIGN_OR_RETURN(out.family, StringField(json, "family", where));
  ASSIGN_OR_RETURN(out.split, StringField(json, "split", where));
  ASSIGN_OR_RETURN(out.category, StringField(json, "category", where));
  ASSIGN_OR_RETURN(out.instruction, StringField(json, "instruction", where));
  if (!json.contains("seed") || !json.at("seed").is_number_unsigned()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ".seed: required unsigned integer"));
  }
  out.seed = json.at("seed").get<uint64_t>();
  if (json.contains("known_gap")) out.known_gap = json.at("known_gap").get<std::string>();
  if (json.contains("refusal")) {
    const Json& refusal = json.at("refusal");
    ASSIGN_OR_RETURN(std::string code, StringField(refusal, "code", absl::StrCat(where, ".refusal")));
    absl::StatusOr<absl::StatusCode> parsed = ParseCode(code);
    if (!parsed.ok()) return absl::InvalidArgumentError(absl::StrCat(where, ".refusal.code: ", parsed.status().message()));
    ASSIGN_OR_RETURN(out.refusal_names, StringField(refusal, "names", absl::StrCat(where, ".refusal")));
    out.refusal = true;
    out.refusal_code = *parsed;
    return out;
  }
  if (!json.contains("subtasks") || !json.at("subtasks").is_array() || json.at("subtasks").empty()) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": needs \"subtasks\" (non-empty array) or \"refusal\""));
  }
  std::set<std::string> picks;
  for (size_t i = 0; i < json.at("subtasks").size(); ++i) {
    const std::string at = absl::StrCat(where, ".subtasks[", i, "]");
    const Json& subtask = json.at("subtasks")[i];
    ExpectedSubtask expected;
    ASSIGN_OR_RETURN(expected.pick, StringField(subtask, "pick", at));
    ASSIGN_OR_RETURN(expected.target, StringField(subtask, "target", at));
    ASSIGN_OR_RETURN(expected.text, StringField(subtask, "text", at));
    if (!picks.insert(expected.pick).second) return absl::InvalidArgumentError(absl::StrCat(at, ".pick: picked twice"));
    out.subtasks.push_back(std::move(expected));
  }
  if (json.contains("edges")) {
    for (size_t i = 0; i < json.at("edges").size(); ++i) {
      const Json& edge = json.at("edges")[i];
      if (!edge.is_array() || edge.size() != 2 || !edge[0].is_string() || !edge[1].is_string() ||
          picks.count(edge[0].get<std::string>()) == 0 || picks.count(edge[1].get<std::string>()) == 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ".edges[", i, "]: must be [earlier pick, later pick] of two expected subtasks"));
      }
      out.edges.emplace_back(edge[0].get<std::string>(), edge[1].get<std::string>());
    }
  }
  return out;
}

// The expected plan as subtasks (ids s1.., predecessors from the edges), for ComparePlans.
std::vector<domain::Subtask> ExpectedPlan(const PhrasingCase& phrasing_case) {
  std::vector<domain::Subtask> plan;
  std::map<std::string, std::string> id_of;
  for (const ExpectedSubtask& expected : phrasing_case.subtasks) {
    domain::Subtask subtask;
    subtask.id = absl::StrCat("s", plan.size() + 1);
    subtask.text = expected.text;
    subtask.pick.object_id = expected.pick;
    subtask.target.object_id = expected.target;
    id_of[expected.pick] = subtask.id;
    plan.push_back(std::move(subtask));
  }
  for (const auto& [earlier, later] : phrasing_case.edges) {
    for (domain::Subtask& subtask : plan) {
      if (subtask.pick.object_id == later) subtask.predecessors.push_back(id_of[earlier]);
    }
  }
  return plan;
}

std::string PlanText(const std::vector<domain::Subtask>& subtasks) {
  std::vector<std::string> parts;
  for (const domain::Subtask& subtask : subtasks) {
    parts.push_back(absl::StrCat(subtask.id, ": ", subtask.pick.object_id, " -> ", subtask.target.object_id,
                                 subtask.predecessors.empty() ? "" : absl::StrCat(" after ", absl::StrJoin(subtask.predecessors, ","))));
  }
  return absl::StrJoin(parts, "; ");
}

void Add(CategoryScore& score, const CaseResult& result) {
  ++score.cases;
  if (result.exact) ++score.exact;
  score.edits += result.edits;
  score.truth_tokens += result.truth_tokens;
}

}  // namespace

absl::StatusOr<std::vector<PhrasingCase>> LoadPhrasingSet(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open phrasing set ", path));
  std::vector<PhrasingCase> cases;
  std::set<std::string> ids;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const absl::string_view stripped = absl::StripAsciiWhitespace(line);
    if (stripped.empty() || absl::StartsWith(stripped, "#")) continue;
    const std::string where = absl::StrCat(path, ":", number);
    Json json;
    try {
      json = Json::parse(stripped);
    } catch (const Json::exception& e) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": not JSON: ", e.what()));
    }
    absl::StatusOr<PhrasingCase> phrasing_case;
    try {
      phrasing_case = CaseFromJson(json, where);
    } catch (const Json::exception& e) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": ", e.what()));
    }
    if (!phrasing_case.ok()) return phrasing_case.status();
    if (!ids.insert(phrasing_case->id).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".id: \"", phrasing_case->id, "\" appears twice"));
    }
    cases.push_back(*std::move(phrasing_case));
  }
  return cases;
}

absl::StatusOr<domain::SceneDescription> PhrasingScene(const PhrasingCase& phrasing_case) {
  tasks::GenerateOptions options;
  options.seed = phrasing_case.seed;
  ASSIGN_OR_RETURN(options.split, tasks::ParseSplit(phrasing_case.split));
  ASSIGN_OR_RETURN(tasks::Episode episode, tasks::GenerateEpisode(phrasing_case.family, options));
  return tasks::DescribeScene(episode);
}

CaseResult EvaluateCase(SubtaskBackend& backend, const PhrasingCase& phrasing_case,
                        const domain::SceneDescription& scene) {
  CaseResult result;
  result.id = phrasing_case.id;
  const absl::StatusOr<SubtaskPlan> plan =
      backend.GenerateSubtasks(EncodedImage{}, scene, phrasing_case.instruction, absl::Now() + absl::Seconds(10));
  if (phrasing_case.refusal) {
    result.truth_tokens = 2;
    if (plan.ok()) {
      result.edits = 2;
      result.detail = absl::StrCat("expected a refusal naming \"", phrasing_case.refusal_names, "\", got a plan: ",
                                   PlanText(plan->subtasks));
      return result;
    }
    const bool code_right = plan.status().code() == phrasing_case.refusal_code;
    const bool names_it = absl::StrContains(plan.status().message(), phrasing_case.refusal_names);
    result.exact = code_right && names_it;
    result.edits = result.exact ? 0 : 1;
    if (!result.exact) result.detail = absl::StrCat("refused, but: ", plan.status().ToString());
    return result;
  }
  const std::vector<domain::Subtask> truth = ExpectedPlan(phrasing_case);
  const PlanComparison no_plan = ComparePlans({}, truth);
  if (!plan.ok()) {
    result.truth_tokens = no_plan.truth_tokens;
    result.edits = no_plan.truth_tokens;
    result.detail = absl::StrCat("no plan: ", plan.status().ToString());
    return result;
  }
  const PlanComparison comparison = ComparePlans(plan->subtasks, truth);
  result.truth_tokens = comparison.truth_tokens;
  result.edits = std::min(comparison.edits, comparison.truth_tokens);
  result.exact = comparison.placements_exact && comparison.precedence_exact;
  if (!result.exact) result.detail = absl::StrCat("got ", PlanText(plan->subtasks), "; expected ", PlanText(truth));
  return result;
}

absl::StatusOr<PhrasingReport> EvaluatePhrasingSet(SubtaskBackend& backend, const std::vector<PhrasingCase>& cases) {
  PhrasingReport report;
  std::map<std::string, domain::SceneDescription> scenes;
  for (const PhrasingCase& phrasing_case : cases) {
    const std::string key = absl::StrCat(phrasing_case.family, "/", phrasing_case.split, "/", phrasing_case.seed);
    auto scene = scenes.find(key);
    if (scene == scenes.end()) {
      absl::StatusOr<domain::SceneDescription> made = PhrasingScene(phrasing_case);
      if (!made.ok()) {
        return absl::InvalidArgumentError(absl::StrCat("case ", phrasing_case.id, ": ", made.status().message()));
      }
      scene = scenes.emplace(key, *std::move(made)).first;
    }
    CaseResult result = EvaluateCase(backend, phrasing_case, scene->second);
    Add(report.by_category[phrasing_case.category], result);
    Add(report.by_family[phrasing_case.family], result);
    Add(report.overall, result);
    report.results.push_back(std::move(result));
  }
  return report;
}

}  // namespace exs2d::subtask
