// Merging bench shards: several finished exs2d_bench runs of the same benchmark over disjoint seeds (pods of
// the Kubernetes Indexed Job in deploy/k8s/bench, or two runs on one machine: seeds 3000..3076, then
// 3077..3199) become one run, so that summary.json, report.md and rounds_chart.png are those one run over the
// union of their episodes would have written (exs2d_bench --merge=DIR1,DIR2,...).
//
// A shard is an exs2d_bench --out folder: its episodes.jsonl and the summary.json beside it (the run
// description: split, families, configurations, grounder). Shards must agree on everything that changes the
// figures (split, families, configurations, ablation base, grounder and its config file, concurrency) and
// must not share an episode (configuration, family, seed, split); each record must belong to its own run.
//
// The merged run: the union of the shards' planned seeds (ascending), episodes planned = configurations x
// families x seeds, episodes run = the records, "stopped early" when some planned episode has no record,
// wall time = the sum of the shards' (the compute spent; shards on a cluster overlap in time), started at the
// earliest shard's start; each shard is listed in RunInfo::merged_from. Records come out in the plan order a
// single run writes (seed, family, configuration).
//
// Errors: INVALID_ARGUMENT naming the file (and the line or field) for an unreadable or malformed shard, a
// mismatch between shards, a record outside its run, or a duplicate episode; fewer than two shards is
// INVALID_ARGUMENT too. Thread-safety: free functions on values; ReadBenchShard reads the file system.
#ifndef EXS2D_TOOLS_BENCH_MERGE_H_
#define EXS2D_TOOLS_BENCH_MERGE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"
#include "tools/bench/episode_record.h"
#include "tools/bench/run_info.h"

namespace exs2d::bench {

// One finished run, as read from its folder.
struct BenchShard {
  std::string source;  // The folder (or episodes.jsonl) it was read from, for messages and merged_from.
  RunInfo run;         // From summary.json's "run".
  std::vector<EpisodeRecord> records;
};

struct MergedRun {
  RunInfo run;  // command is left empty: the caller records its own command line.
  std::vector<EpisodeRecord> records;
};

// summary.json's "run" object → RunInfo. `source` names the file in errors.
absl::StatusOr<RunInfo> RunInfoFromJson(const nlohmann::json& run, const std::string& source);

// `path`: a bench --out folder or the episodes.jsonl in one; summary.json is read from the same folder.
absl::StatusOr<BenchShard> ReadBenchShard(const std::string& path);

absl::StatusOr<MergedRun> MergeShards(const std::vector<BenchShard>& shards);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_MERGE_H_
