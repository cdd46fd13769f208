#include "tools/bench/merge.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::bench {
namespace {

using nlohmann::json;

absl::StatusOr<std::string> ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return absl::InvalidArgumentError(absl::StrCat("--merge: cannot read ", path.string()));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A field of summary.json's "run" of the expected JSON type, or INVALID_ARGUMENT naming it.
template <typename T>
absl::Status Field(const json& run, const char* name, const std::string& source, bool required, T* out) {
  auto it = run.find(name);
  if (it == run.end()) {
    if (!required) return absl::OkStatus();
    return absl::InvalidArgumentError(absl::StrCat("--merge: ", source, ": run.", name, " is missing"));
  }
  try {
    *out = it->template get<T>();
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("--merge: ", source, ": run.", name, ": ", e.what()));
  }
  return absl::OkStatus();
}

std::string EpisodeKey(const EpisodeRecord& r) {
  return absl::StrCat(r.config, " ", r.family, " seed ", r.seed, " (", r.split, ")");
}

// One field two shards must agree on.
template <typename T>
absl::Status Same(const char* field, const T& first, const T& other, const BenchShard& first_shard,
                  const BenchShard& other_shard) {
  if (first == other) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "--merge: ", other_shard.source, " was run with ", field, " ", json(other).dump(), ", but ",
      first_shard.source, " with ", json(first).dump(), ": only runs of the same benchmark can be merged"));
}

absl::Status CheckRecordsBelong(const BenchShard& shard) {
  const RunInfo& run = shard.run;
  const std::set<std::string> configs(run.configs.begin(), run.configs.end());
  const std::set<std::string> families(run.families.begin(), run.families.end());
  const std::set<uint64_t> seeds(run.seeds.begin(), run.seeds.end());
  for (size_t i = 0; i < shard.records.size(); ++i) {
    const EpisodeRecord& r = shard.records[i];
    std::string why;
    if (!configs.count(r.config)) {
      why = absl::StrCat("configuration '", r.config, "' is not among its run's (",
                         absl::StrJoin(run.configs, ","), ")");
    } else if (!families.count(r.family)) {
      why = absl::StrCat("family '", r.family, "' is not among its run's");
    } else if (!seeds.count(r.seed)) {
      why = absl::StrCat("seed ", r.seed, " is not among its run's seeds");
    } else if (r.split != run.split) {
      why = absl::StrCat("split '", r.split, "' is not its run's ('", run.split, "')");
    } else if (!r.grounder.empty() && !run.grounder.empty() && r.grounder != run.grounder) {
      why = absl::StrCat("grounder '", r.grounder, "' is not its run's ('", run.grounder, "')");
    }
    if (!why.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--merge: ", shard.source, " line ", i + 1, " (", EpisodeKey(r), "): ", why));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<RunInfo> RunInfoFromJson(const json& run, const std::string& source) {
  if (!run.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat("--merge: ", source, ": no \"run\" object"));
  }
  RunInfo info;
  info.ablation_base.clear();
  for (absl::Status s : {
           Field(run, "command", source, false, &info.command),
           Field(run, "split", source, true, &info.split),
           Field(run, "grounder", source, false, &info.grounder),
           Field(run, "grounder_config", source, false, &info.grounder_config),
           Field(run, "families", source, true, &info.families),
           Field(run, "seeds", source, true, &info.seeds),
           Field(run, "configs", source, true, &info.configs),
           Field(run, "ablation_base", source, false, &info.ablation_base),
           Field(run, "concurrency", source, false, &info.concurrency),
           Field(run, "episodes_planned", source, false, &info.episodes_planned),
           Field(run, "episodes_run", source, false, &info.episodes_run),
           Field(run, "stopped_early", source, false, &info.stopped_early),
           Field(run, "wall_time_s", source, false, &info.wall_time_s),
           Field(run, "reaggregated", source, false, &info.reaggregated),
           Field(run, "started_at", source, false, &info.started_at),
           Field(run, "host", source, false, &info.host),
       }) {
    if (!s.ok()) return s;
  }
  if (info.ablation_base.empty()) info.ablation_base = "dual_optimal";
  return info;
}

absl::StatusOr<BenchShard> ReadBenchShard(const std::string& path) {
  std::filesystem::path folder(path);
  std::filesystem::path episodes = folder / "episodes.jsonl";
  if (!std::filesystem::is_directory(folder)) {
    episodes = folder;
    folder = folder.parent_path();
  }
  BenchShard shard;
  shard.source = folder.string();
  absl::StatusOr<std::string> lines = ReadFile(episodes);
  if (!lines.ok()) return lines.status();
  absl::StatusOr<std::vector<EpisodeRecord>> records = ParseEpisodeLines(*lines);
  if (!records.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--merge: ", episodes.string(), ": ", records.status().message()));
  }
  shard.records = *std::move(records);
  const std::filesystem::path summary_path = folder / "summary.json";
  absl::StatusOr<std::string> summary_text = ReadFile(summary_path);
  if (!summary_text.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(summary_text.status().message(),
                                                   " (a shard is a finished exs2d_bench --out folder: its "
                                                   "episodes.jsonl and summary.json)"));
  }
  const json summary = json::parse(*summary_text, nullptr, /*allow_exceptions=*/false);
  if (summary.is_discarded()) {
    return absl::InvalidArgumentError(absl::StrCat("--merge: ", summary_path.string(), ": not JSON"));
  }
  absl::StatusOr<RunInfo> run = RunInfoFromJson(summary.value("run", json()), summary_path.string());
  if (!run.ok()) return run.status();
  shard.run = *std::move(run);
  return shard;
}

absl::StatusOr<MergedRun> MergeShards(const std::vector<BenchShard>& shards) {
  if (shards.size() < 2) {
    return absl::InvalidArgumentError("--merge: give at least two runs' folders, comma-separated");
  }
  const BenchShard& first = shards.front();
  for (const BenchShard& shard : shards) {
    const RunInfo& a = first.run;
    const RunInfo& b = shard.run;
    for (absl::Status s : {
             Same("split", a.split, b.split, first, shard),
             Same("families", a.families, b.families, first, shard),
             Same("configurations", a.configs, b.configs, first, shard),
             Same("ablation base", a.ablation_base, b.ablation_base, first, shard),
             Same("grounder", a.grounder, b.grounder, first, shard),
             Same("grounder config", a.grounder_config, b.grounder_config, first, shard),
             Same("concurrency", a.concurrency, b.concurrency, first, shard),
         }) {
      if (!s.ok()) return s;
    }
  }
  for (const BenchShard& shard : shards) {
    if (absl::Status s = CheckRecordsBelong(shard); !s.ok()) return s;
  }

  MergedRun merged;
  RunInfo& run = merged.run;
  run = first.run;
  run.command.clear();
  run.reaggregated = true;
  run.wall_time_s = 0.0;
  run.episodes_run = 0;
  std::set<uint64_t> seeds;
  std::set<std::string> hosts;
  std::map<std::string, std::string> seen;  // Episode key → the shard that has it.
  for (const BenchShard& shard : shards) {
    seeds.insert(shard.run.seeds.begin(), shard.run.seeds.end());
    hosts.insert(shard.run.host);
    run.wall_time_s += shard.run.wall_time_s;
    if (!shard.run.started_at.empty() && (run.started_at.empty() || shard.run.started_at < run.started_at))
      run.started_at = shard.run.started_at;  // RFC 3339 UTC strings sort by time.
    for (const EpisodeRecord& r : shard.records) {
      const std::string key = EpisodeKey(r);
      auto [it, inserted] = seen.emplace(key, shard.source);
      if (!inserted) {
        return absl::InvalidArgumentError(absl::StrCat("--merge: episode ", key, " is in both ", it->second,
                                                       " and ", shard.source,
                                                       ": shards must cover disjoint episodes"));
      }
      merged.records.push_back(r);
    }
    MergedShard info;
    info.source = shard.source;
    info.command = shard.run.command;
    info.seeds = shard.run.seeds;
    info.episodes_run = static_cast<int>(shard.records.size());
    info.stopped_early = shard.run.stopped_early;
    info.wall_time_s = shard.run.wall_time_s;
    info.started_at = shard.run.started_at;
    info.host = shard.run.host;
    run.merged_from.push_back(std::move(info));
  }
  // Listed by first seed, whatever order the folders were given in.
  std::stable_sort(
      run.merged_from.begin(), run.merged_from.end(), [](const MergedShard& a, const MergedShard& b) {
        const uint64_t first_a = a.seeds.empty() ? 0 : *std::min_element(a.seeds.begin(), a.seeds.end());
        const uint64_t first_b = b.seeds.empty() ? 0 : *std::min_element(b.seeds.begin(), b.seeds.end());
        return first_a < first_b;
      });
  run.seeds.assign(seeds.begin(), seeds.end());
  run.host = hosts.size() == 1 ? *hosts.begin() : "the hosts of the runs below";
  run.episodes_run = static_cast<int>(merged.records.size());
  run.episodes_planned = static_cast<int>(run.configs.size() * run.families.size() * run.seeds.size());
  run.stopped_early = run.episodes_run < run.episodes_planned;

  // The order a single run writes (bench_runner.h PlanEpisodes): seed, then family, then configuration.
  std::map<std::string, size_t> family_index, config_index;
  for (size_t i = 0; i < run.families.size(); ++i) family_index[run.families[i]] = i;
  for (size_t i = 0; i < run.configs.size(); ++i) config_index[run.configs[i]] = i;
  std::stable_sort(merged.records.begin(), merged.records.end(),
                   [&](const EpisodeRecord& a, const EpisodeRecord& b) {
                     return std::make_tuple(a.seed, family_index[a.family], config_index[a.config]) <
                            std::make_tuple(b.seed, family_index[b.family], config_index[b.config]);
                   });
  return merged;
}

}  // namespace exs2d::bench
