#include "tools/bench/episode_record.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace exs2d::bench {
namespace {

using nlohmann::json;

template <typename T>
absl::Status Read(const json& object, const char* key, T* out, bool required = true) {
  auto it = object.find(key);
  if (it == object.end() || it->is_null()) {
    if (required)
      return absl::InvalidArgumentError(absl::StrCat("episode record: missing field '", key, "'"));
    return absl::OkStatus();
  }
  try {
    *out = it->get<T>();
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("episode record: field '", key, "': ", e.what()));
  }
  return absl::OkStatus();
}

double Round6(double value) { return std::round(value * 1e6) / 1e6; }

std::vector<std::string> DistinctShort(const std::vector<std::string>& reasons) {
  std::vector<std::string> out;
  for (const std::string& reason : reasons) {
    std::string shortened = reason.substr(0, kMaxReasonChars);
    if (std::find(out.begin(), out.end(), shortened) == out.end()) out.push_back(std::move(shortened));
  }
  return out;
}

}  // namespace

std::string ReasonCategory(const std::string& reason) {
  std::string out;
  out.reserve(reason.size());
  size_t i = 0;
  const auto is_digit = [&](size_t k) {
    return k < reason.size() && std::isdigit(static_cast<unsigned char>(reason[k]));
  };
  while (i < reason.size()) {
    const char c = reason[i];
    // " (127.0.0.1:4551)" and similar host:port groups after a service name.
    if (c == ' ' && i + 1 < reason.size() && reason[i + 1] == '(') {
      const size_t close = reason.find(')', i);
      if (close != std::string::npos) {
        const std::string inner = reason.substr(i + 2, close - i - 2);
        if (inner.find(':') != std::string::npos && inner.find(' ') == std::string::npos && !inner.empty() &&
            std::isdigit(static_cast<unsigned char>(inner.back()))) {
          i = close + 1;
          continue;
        }
      }
    }
    // Subtask ids: s5, "s12".
    if (c == 's' && is_digit(i + 1) && (i == 0 || !std::isalnum(static_cast<unsigned char>(reason[i - 1])))) {
      out += "s#";
      i += 1;
      while (is_digit(i)) ++i;
      continue;
    }
    // Numbers, signed and with decimals.
    if (is_digit(i) || (c == '-' && is_digit(i + 1) &&
                        (i == 0 || !std::isalnum(static_cast<unsigned char>(reason[i - 1]))))) {
      if (i > 0 && std::isalpha(static_cast<unsigned char>(reason[i - 1]))) {
        // Part of a word ("pro630"): keep the word.
        while (i < reason.size() && std::isalnum(static_cast<unsigned char>(reason[i]))) out += reason[i++];
        continue;
      }
      out += '#';
      ++i;
      while (is_digit(i) || (i < reason.size() && reason[i] == '.' && is_digit(i + 1))) ++i;
      continue;
    }
    out += c;
    ++i;
  }
  if (out.size() > 160) out = out.substr(0, 157) + "...";
  return out;
}

const std::vector<std::string>& StageNames() {
  static const auto* names = new std::vector<std::string>{"capture", "describe", "generate", "ground",
                                                          "plan",    "execute",  "evaluate"};
  return *names;
}

const std::vector<std::string>& OverheadStageNames() {
  static const auto* names =
      new std::vector<std::string>{"capture", "describe", "generate", "ground", "plan"};
  return *names;
}

std::string EpisodeRecord::FailureReason() const {
  if (Success()) return "";
  if (!error.empty()) return absl::StrCat("call failed: ", error);
  if (!finished) return "stream ended without TaskFinished";
  if (status != "SUCCEEDED" && !subtask_failures.empty()) {
    // The outcome and the first subtask given up on with its own reason: comparable across episodes (the
    // task's message also counts subtasks and quotes the subtask's text).
    return absl::StrCat("task ", status, ", first failure: ", subtask_failures.front());
  }
  if (status != "SUCCEEDED" && !status_message.empty())
    return absl::StrCat("task ", status, ": ", status_message);
  if (!subtask_failures.empty()) return absl::StrCat("subtask failed: ", subtask_failures.front());
  if (status != "SUCCEEDED") return absl::StrCat("task ", status);
  if (!reward_available) return "reward not available";
  return absl::StrFormat("reward %.3f below %.2f", reward, kSuccessReward);
}

uint32_t EpisodeRecord::PaperSteps() const {
  if (Success()) return rounds;
  const uint32_t plan = single_arm_steps > 0 ? single_arm_steps : subtasks_total;
  return std::max(plan, rounds);
}

double EpisodeRecord::StageSeconds(const std::string& stage) const {
  auto it = stage_seconds.find(stage);
  return it == stage_seconds.end() ? 0.0 : it->second;
}

json EpisodeRecordToJson(const EpisodeRecord& r) {
  json stages = json::object();
  for (const auto& [stage, seconds] : r.stage_seconds) stages[stage] = Round6(seconds);
  return json{{"config", r.config},
              {"family", r.family},
              {"seed", r.seed},
              {"split", r.split},
              {"grounder", r.grounder},
              {"finished", r.finished},
              {"task_id", r.task_id},
              {"status", r.status},
              {"status_message", r.status_message},
              {"error", r.error},
              {"success", r.Success()},
              {"reward", Round6(r.reward)},
              {"reward_available", r.reward_available},
              {"rounds", r.rounds},
              {"rounds_lower_bound", r.rounds_lower_bound},
              {"rounds_physical_bound", r.rounds_physical_bound},
              {"rounds_reach_bound", r.rounds_reach_bound},
              {"single_arm_steps", r.single_arm_steps},
              {"paper_steps", r.PaperSteps()},
              {"cost_m", Round6(r.cost_m)},
              {"subtasks_total", r.subtasks_total},
              {"subtasks_done", r.subtasks_done},
              {"subtasks_failed", r.subtasks_failed},
              {"retries", r.retries},
              {"stage_times_s", stages},
              {"wall_time_s", Round6(r.wall_time_s)},
              {"motion_time_s", Round6(r.motion_time_s)},
              {"fallback_rounds", r.fallback_rounds},
              {"fallback_reasons", DistinctShort(r.fallback_reasons)},
              {"subtask_failures", DistinctShort(r.subtask_failures)},
              {"retry_reasons", DistinctShort(r.retry_reasons)},
              {"client_wall_s", Round6(r.client_wall_s)},
              {"failure_reason", r.FailureReason()}};
}

absl::StatusOr<EpisodeRecord> EpisodeRecordFromJson(const json& j) {
  if (!j.is_object()) return absl::InvalidArgumentError("episode record: not a JSON object");
  EpisodeRecord r;
  absl::Status s;
  s.Update(Read(j, "config", &r.config));
  s.Update(Read(j, "family", &r.family));
  s.Update(Read(j, "seed", &r.seed));
  s.Update(Read(j, "split", &r.split));
  s.Update(Read(j, "grounder", &r.grounder, false));
  s.Update(Read(j, "finished", &r.finished));
  s.Update(Read(j, "task_id", &r.task_id, false));
  s.Update(Read(j, "status", &r.status));
  s.Update(Read(j, "status_message", &r.status_message, false));
  s.Update(Read(j, "error", &r.error, false));
  s.Update(Read(j, "reward", &r.reward));
  s.Update(Read(j, "reward_available", &r.reward_available));
  s.Update(Read(j, "rounds", &r.rounds));
  s.Update(Read(j, "rounds_lower_bound", &r.rounds_lower_bound));
  s.Update(Read(j, "rounds_physical_bound", &r.rounds_physical_bound, false));
  s.Update(Read(j, "rounds_reach_bound", &r.rounds_reach_bound, false));
  s.Update(Read(j, "single_arm_steps", &r.single_arm_steps, false));
  s.Update(Read(j, "cost_m", &r.cost_m));
  s.Update(Read(j, "subtasks_total", &r.subtasks_total, false));
  s.Update(Read(j, "subtasks_done", &r.subtasks_done, false));
  s.Update(Read(j, "subtasks_failed", &r.subtasks_failed, false));
  s.Update(Read(j, "retries", &r.retries, false));
  s.Update(Read(j, "stage_times_s", &r.stage_seconds, false));
  s.Update(Read(j, "wall_time_s", &r.wall_time_s));
  s.Update(Read(j, "motion_time_s", &r.motion_time_s, false));
  s.Update(Read(j, "fallback_rounds", &r.fallback_rounds, false));
  s.Update(Read(j, "fallback_reasons", &r.fallback_reasons, false));
  s.Update(Read(j, "subtask_failures", &r.subtask_failures, false));
  s.Update(Read(j, "retry_reasons", &r.retry_reasons, false));
  s.Update(Read(j, "client_wall_s", &r.client_wall_s, false));
  if (!s.ok()) return s;
  if (r.config.empty()) return absl::InvalidArgumentError("episode record: field 'config' is empty");
  if (r.family.empty()) return absl::InvalidArgumentError("episode record: field 'family' is empty");
  if (r.reward < 0.0 || r.reward > 1.0 + 1e-9) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode record: field 'reward' ", r.reward, " not in [0, 1]"));
  }
  return r;
}

absl::StatusOr<std::vector<EpisodeRecord>> ParseEpisodeLines(const std::string& text) {
  std::vector<EpisodeRecord> records;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = absl::StripAsciiWhitespace(line);
    if (line.empty()) continue;
    json parsed = json::parse(line.begin(), line.end(), nullptr, /*allow_exceptions=*/false);
    if (parsed.is_discarded()) {
      return absl::InvalidArgumentError(absl::StrCat("episodes line ", line_number, ": not valid JSON"));
    }
    absl::StatusOr<EpisodeRecord> record = EpisodeRecordFromJson(parsed);
    if (!record.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("episodes line ", line_number, ": ", record.status().message()));
    }
    records.push_back(*std::move(record));
  }
  return records;
}

}  // namespace exs2d::bench
