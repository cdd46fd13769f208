#include "tools/bench/episode_record.h"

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

}  // namespace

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
  if (status != "SUCCEEDED" && !status_message.empty()) return status_message;
  if (!subtask_failures.empty()) return absl::StrCat("subtask failed: ", subtask_failures.front());
  if (status != "SUCCEEDED") return absl::StrCat("task ", status);
  if (!reward_available) return "reward not available";
  return absl::StrFormat("reward %.3f below %.2f", reward, kSuccessReward);
}

double EpisodeRecord::StageSeconds(const std::string& stage) const {
  auto it = stage_seconds.find(stage);
  return it == stage_seconds.end() ? 0.0 : it->second;
}

json EpisodeRecordToJson(const EpisodeRecord& r) {
  json stages = json::object();
  for (const auto& [stage, seconds] : r.stage_seconds) stages[stage] = seconds;
  return json{{"config", r.config},
              {"family", r.family},
              {"seed", r.seed},
              {"split", r.split},
              {"finished", r.finished},
              {"task_id", r.task_id},
              {"status", r.status},
              {"status_message", r.status_message},
              {"error", r.error},
              {"success", r.Success()},
              {"reward", r.reward},
              {"reward_available", r.reward_available},
              {"rounds", r.rounds},
              {"rounds_lower_bound", r.rounds_lower_bound},
              {"cost_m", r.cost_m},
              {"subtasks_total", r.subtasks_total},
              {"subtasks_done", r.subtasks_done},
              {"subtasks_failed", r.subtasks_failed},
              {"retries", r.retries},
              {"stage_times_s", stages},
              {"wall_time_s", r.wall_time_s},
              {"motion_time_s", r.motion_time_s},
              {"fallback_rounds", r.fallback_rounds},
              {"fallback_reasons", r.fallback_reasons},
              {"subtask_failures", r.subtask_failures},
              {"retry_reasons", r.retry_reasons},
              {"client_wall_s", r.client_wall_s},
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
  s.Update(Read(j, "finished", &r.finished));
  s.Update(Read(j, "task_id", &r.task_id, false));
  s.Update(Read(j, "status", &r.status));
  s.Update(Read(j, "status_message", &r.status_message, false));
  s.Update(Read(j, "error", &r.error, false));
  s.Update(Read(j, "reward", &r.reward));
  s.Update(Read(j, "reward_available", &r.reward_available));
  s.Update(Read(j, "rounds", &r.rounds));
  s.Update(Read(j, "rounds_lower_bound", &r.rounds_lower_bound));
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
