// exs2d_bench: the ExS2D benchmark (issue 8). Runs N seeded episodes per task family and configuration
// through the orchestrator's public ExecuteTask API, several at once (each episode in its own simulated
// world), prints progress while it runs, and writes to --out:
//   episodes.jsonl    one JSON record per episode (reward, rounds, bound, Cost, stage times, failure reason)
//   summary.json      the run, per-family / pooled / macro figures per configuration, target verdicts
//   report.md         Table I, Table II, targets with PASS/FAIL and why, overhead, failures
//   rounds_chart.png  rounds per family and configuration, with the lower bound
//
//   exs2d_bench --address=127.0.0.1:50050 --out=results/bench --episodes=50 --split=eval
//       [--modes=sequential,dual_paper_greedy,dual_optimal] [--ablations=table2] [--concurrency=4]
//   exs2d_bench --from=results/bench/episodes.jsonl --out=results/bench   (re-aggregate, no server)
//   exs2d_bench --fewshot=1:DIR1,10:DIR2,100:DIR3 --out=DIR   (few-shot curve from finished runs, fewshot.h)
//   exs2d_bench --merge=DIR1,DIR2,... --out=DIR   (one run's outputs from shards over disjoint seeds,
//   merge.h)
//
// --grounder / --grounder_config record which grounding backend the stack runs (tools/bench.sh sets them
// from its own --grounder); --oracle_from=DIR adds Table II's oracle row from a run made with
// --grounder=oracle.
//
// tools/bench.sh starts the services around it. Exit code: 0 when every output was written, whatever the
// verdicts (also when a time budget or Ctrl-C stopped the run early: the report says so); 3 with
// --fail_on_targets when a target FAILs; 1 on an output error or when no episode finished; 2 on a bad flag.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "nlohmann/json.hpp"
#include "tools/bench/bench_config.h"
#include "tools/bench/bench_runner.h"
#include "tools/bench/episode_client.h"
#include "tools/bench/episode_record.h"
#include "tools/bench/fewshot.h"
#include "tools/bench/markdown_report.h"
#include "tools/bench/merge.h"
#include "tools/bench/physical_bound.h"
#include "tools/bench/rounds_chart.h"
#include "tools/bench/run_info.h"
#include "tools/bench/summary.h"
#include "tools/bench/summary_json.h"
#include "tools/bench/target_check.h"

ABSL_FLAG(std::string, address, "127.0.0.1:50050", "Orchestrator address (host:port).");
ABSL_FLAG(std::string, out, "out/bench", "Output folder (created).");
ABSL_FLAG(int, episodes, 50, "Episodes per family (seeds seed_start .. seed_start + episodes - 1).");
ABSL_FLAG(uint64_t, seed_start, 1000, "First seed.");
ABSL_FLAG(std::string, seeds, "", "Explicit comma-separated seeds; overrides --episodes and --seed_start.");
ABSL_FLAG(std::string, split, "eval", "Color/shape split: eval or train.");
ABSL_FLAG(std::string, families, "stack-blocks-in-zone,blocks-in-bowls,symmetric-letters,assemble-kit",
          "Comma-separated task families: the four of Table I by default; issue 16's roll-in-bowl-then-lid, "
          "carry-tray-to-stand and fold-cloth (their two subtasks share a simultaneity group) by name.");
ABSL_FLAG(std::string, modes, "sequential,dual_paper_greedy,dual_optimal",
          "Comma-separated main modes: sequential, dual_paper_greedy, dual_optimal.");
ABSL_FLAG(
    std::string, ablations, "",
    "Comma-separated ablations: no_mask, fixed_mask, no_precedence, fixed_allocation, infer_precedence; "
    "'table2' for the first four, 'all' for every one.");
ABSL_FLAG(
    std::string, ablation_base, "dual_optimal",
    "Dual mode the mask and infer_precedence ablations start from (dual_optimal or dual_paper_greedy).");
ABSL_FLAG(
    int, concurrency, 2,
    "Episodes running at once (each in its own simulated world); more than the cores adds contention to "
    "the per-round overhead.");
ABSL_FLAG(double, deadline_s, 300, "Deadline per episode, seconds (TaskOptions.deadline_s).");
ABSL_FLAG(uint32_t, max_rounds, 0, "Round limit per episode; 0 uses the episode's or the server's.");
ABSL_FLAG(uint32_t, max_retries, 0, "Retries per subtask; 0 uses the server default.");
ABSL_FLAG(double, time_budget_s, 0, "Start no episode after this many seconds (0: no budget).");
ABSL_FLAG(
    std::string, from, "",
    "Re-aggregate this episodes.jsonl (and the summary.json beside it, for the run description) instead "
    "of running episodes.");
ABSL_FLAG(std::string, merge, "",
          "Comma-separated folders of finished runs of the same benchmark over disjoint seeds (shards): "
          "write the outputs one run over all their episodes would have written, and run no episode.");
ABSL_FLAG(std::string, command, "", "Command line to record in the report (default: this binary's own).");
ABSL_FLAG(std::string, grounder, "",
          "The grounding backend the stack runs (classical, learned, oracle), recorded in every output; "
          "tools/bench.sh sets it from its --grounder.");
ABSL_FLAG(std::string, grounder_config, "", "The grounding config file the stack was given (recorded).");
ABSL_FLAG(std::string, oracle_from, "",
          "A finished bench run's folder (or its episodes.jsonl) made with --grounder=oracle: its "
          "--ablation_base episodes become Table II's 'with oracle' row.");
ABSL_FLAG(std::string, fewshot, "",
          "DEMOS:DIR,... of finished bench runs (one per demonstration count): write the few-shot curve "
          "(fewshot.json, fewshot.md, fewshot_chart.png) to --out and run no episode.");
ABSL_FLAG(std::string, fewshot_config, "dual_optimal", "The configuration the few-shot curve reads.");
ABSL_FLAG(bool, fail_on_targets, false, "Exit 3 when a target FAILs.");
ABSL_FLAG(
    std::string, cell_file, "deploy/cells/sim_default.yaml",
    "The sim cell's YAML (the arm gateway's and coordinator's), for each episode's physical rounds bound "
    "(tools/bench/physical_bound.h); empty: not computed.");

namespace {

namespace bench = exs2d::bench;

std::atomic<bool> g_interrupted{false};

void OnSignal(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

absl::StatusOr<std::vector<uint64_t>> Seeds() {
  std::vector<uint64_t> seeds;
  const std::string list = absl::GetFlag(FLAGS_seeds);
  if (!list.empty()) {
    for (absl::string_view part : absl::StrSplit(list, ',', absl::SkipWhitespace())) {
      uint64_t seed;
      if (!absl::SimpleAtoi(part, &seed))
        return absl::InvalidArgumentError(absl::StrCat("--seeds: '", part, "'"));
      if (std::find(seeds.begin(), seeds.end(), seed) == seeds.end()) seeds.push_back(seed);
    }
    if (seeds.empty()) return absl::InvalidArgumentError("--seeds: no seed given");
    return seeds;
  }
  const int episodes = absl::GetFlag(FLAGS_episodes);
  if (episodes < 1) return absl::InvalidArgumentError("--episodes: must be at least 1");
  for (int i = 0; i < episodes; ++i) seeds.push_back(absl::GetFlag(FLAGS_seed_start) + i);
  return seeds;
}

std::string Quote(const std::string& arg) {
  if (arg.find_first_of(" \t'\"$") == std::string::npos) return arg;
  return absl::StrCat("'", arg, "'");
}

// Running figures per configuration for the progress lines.
struct Running {
  int done = 0, successes = 0, finished = 0;
  double rounds = 0.0, bound = 0.0, reward = 0.0;
};

std::string Progress(int done, int total, absl::Duration elapsed, const bench::EpisodeRecord& r,
                     const std::vector<std::string>& order, const std::map<std::string, Running>& running) {
  std::string line = absl::StrFormat(
      "[%4d/%d %3.0f%% %5.0fs] %s %s seed %u: %s reward %.3f rounds %u (bound %u, physical %u) %.1fs", done,
      total, 100.0 * done / total, absl::ToDoubleSeconds(elapsed), r.config, r.family, r.seed,
      r.Success() ? "ok  " : "FAIL", r.reward, r.rounds, r.rounds_lower_bound, r.rounds_physical_bound,
      r.client_wall_s);
  if (!r.Success()) absl::StrAppend(&line, " (", r.FailureReason().substr(0, 80), ")");
  absl::StrAppend(&line, "\n      ");
  for (const std::string& name : order) {
    auto it = running.find(name);
    if (it == running.end() || it->second.done == 0) continue;
    const Running& s = it->second;
    absl::StrAppend(&line,
                    absl::StrFormat(" | %s: %d done, strict %.1f%%, SR %.1f, rounds %.2f (bound %.2f)", name,
                                    s.done, 100.0 * s.successes / s.done, 100.0 * s.reward / s.done, s.finished ? s.rounds / s.finished : 0.0,
                                    s.finished ? s.bound / s.finished : 0.0));
  }
  return line;
}

absl::Status WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", path.string()));
  return absl::OkStatus();
}

// The named configurations, main modes first, in report order.
absl::StatusOr<std::vector<bench::BenchConfig>> ConfigsNamed(const std::set<std::string>& names,
                                                             const std::string& ablation_base) {
  std::vector<std::string> main_names, ablation_names;
  for (const std::string& n : bench::MainModeNames()) {
    if (names.count(n)) main_names.push_back(n);
  }
  for (const std::string& n : bench::AblationNames()) {
    if (names.count(n)) ablation_names.push_back(n);
  }
  if (main_names.size() + ablation_names.size() != names.size()) {
    return absl::InvalidArgumentError("--from/--merge: a run names an unknown configuration");
  }
  std::vector<bench::BenchConfig> configs;
  if (!main_names.empty()) {
    absl::StatusOr<std::vector<bench::BenchConfig>> main =
        bench::ParseMainModes(absl::StrJoin(main_names, ","));
    if (!main.ok()) return main.status();
    configs = *main;
  }
  absl::StatusOr<std::vector<bench::BenchConfig>> ablations =
      bench::ParseAblations(absl::StrJoin(ablation_names, ","), ablation_base);
  if (!ablations.ok()) return ablations.status();
  configs.insert(configs.end(), ablations->begin(), ablations->end());
  return configs;
}

// --from: the configurations named in the records.
absl::StatusOr<std::vector<bench::BenchConfig>> ConfigsOf(const std::vector<bench::EpisodeRecord>& records,
                                                          const std::string& ablation_base) {
  std::set<std::string> names;
  for (const bench::EpisodeRecord& r : records) names.insert(r.config);
  return ConfigsNamed(names, ablation_base);
}

// The 1-minute load average (Linux /proc/loadavg), or "?" elsewhere: the per-round overhead depends on what
// else shares the cores, so the report records it.
std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string first;
  if (!(in >> first)) return "?";
  return first;
}

int Fail(const absl::Status& status, int code) {
  std::fprintf(stderr, "exs2d_bench: %s\n", std::string(status.message()).c_str());
  return code;
}

// What the bench knows of an episode from its seed alone (0s without a cell file).
struct EpisodeFacts {
  uint32_t physical_rounds = 0;   // physical_bound.h, the planner's IK filter.
  uint32_t reach_rounds = 0;      // The same count with closed-form IK reach (0 when not computed).
  uint32_t single_arm_steps = 0;  // Ground-truth subtasks + handoffs: the paper's single-arm plan.
};

void ApplyFacts(const EpisodeFacts& facts, bench::EpisodeRecord* r) {
  if (r->rounds_physical_bound == 0) r->rounds_physical_bound = facts.physical_rounds;
  if (r->rounds_reach_bound == 0) r->rounds_reach_bound = facts.reach_rounds;
  if (r->single_arm_steps == 0) r->single_arm_steps = facts.single_arm_steps;
}

// Episode facts by (family, seed, split), computed once each (about 1 ms).
class PhysicalBounds {
 public:
  static absl::StatusOr<std::unique_ptr<PhysicalBounds>> Create(const std::string& cell_file) {
    auto bounds = std::make_unique<PhysicalBounds>();
    if (cell_file.empty()) return bounds;
    absl::StatusOr<std::unique_ptr<bench::PhysicalBound>> bound = bench::PhysicalBound::Create(cell_file);
    if (!bound.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--cell_file: ", bound.status().message()));
    }
    bounds->bound_ = std::shared_ptr<const bench::PhysicalBound>(*std::move(bound));
    return bounds;
  }
  // 0s without a cell file.
  absl::StatusOr<EpisodeFacts> Facts(const std::string& family, uint64_t seed, const std::string& split) {
    if (bound_ == nullptr) return EpisodeFacts{};
    const std::string key = absl::StrCat(family, "/", seed, "/", split);
    absl::MutexLock lock(&mutex_);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    absl::StatusOr<bench::EpisodeBound> computed = bound_->Compute(family, seed, split);
    if (!computed.ok()) {
      return absl::Status(computed.status().code(),
                          absl::StrCat("physical bound of ", key, ": ", computed.status().message()));
    }
    EpisodeFacts facts;
    facts.physical_rounds = static_cast<uint32_t>(computed->rounds);
    facts.reach_rounds = static_cast<uint32_t>(std::max(0, computed->reach_rounds));
    facts.single_arm_steps = static_cast<uint32_t>(computed->subtasks + computed->relays.size());
    return cache_[key] = facts;
  }

 private:
  std::shared_ptr<const bench::PhysicalBound> bound_;
  absl::Mutex mutex_;
  std::map<std::string, EpisodeFacts> cache_;
};


absl::StatusOr<std::vector<bench::EpisodeRecord>> ReadEpisodes(const std::string& flag, std::string path) {
  if (std::filesystem::is_directory(path)) path = (std::filesystem::path(path) / "episodes.jsonl").string();
  std::ifstream in(path);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(flag, ": cannot read ", path));
  std::stringstream text;
  text << in.rdbuf();
  absl::StatusOr<std::vector<bench::EpisodeRecord>> parsed = bench::ParseEpisodeLines(text.str());
  if (!parsed.ok()) return absl::InvalidArgumentError(absl::StrCat(flag, ": ", path, ": ", parsed.status().message()));
  return parsed;
}

// --oracle_from: the ablation base's episodes of an oracle-grounder run, summarised like ours.
absl::StatusOr<bench::OracleRow> LoadOracleRow(const std::string& from, const bench::RunInfo& run) {
  absl::StatusOr<std::vector<bench::EpisodeRecord>> records = ReadEpisodes("--oracle_from", from);
  if (!records.ok()) return records.status();
  const std::string base = run.ablation_base.empty() ? std::string(bench::kDualOptimal) : run.ablation_base;
  absl::StatusOr<std::vector<bench::BenchConfig>> config = bench::ParseMainModes(base);
  if (!config.ok()) return config.status();
  const bench::Summary summary = bench::Summarize(*records, *config, run.families);
  const bench::ConfigSummary* found = summary.Find(base);
  if (found == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("--oracle_from: ", from, " has no episode of configuration '", base, "'"));
  }
  bench::OracleRow row;
  row.summary = *found;
  row.source = std::filesystem::is_directory(from) ? (std::filesystem::path(from) / "episodes.jsonl").string() : from;
  std::set<std::string> grounders;
  for (const bench::EpisodeRecord& r : *records) {
    if (r.config == base) grounders.insert(r.grounder);
  }
  if (grounders.size() == 1) row.grounder = *grounders.begin();
  if (!row.grounder.empty() && row.grounder != "oracle") {
    std::fprintf(stderr, "exs2d_bench: warning: --oracle_from %s was run with grounder '%s', not 'oracle'\n",
                 from.c_str(), row.grounder.c_str());
  }
  return row;
}

// --fewshot: the curve from finished runs; no episode is run.
int RunFewShot(const std::filesystem::path& out_dir, const std::vector<std::string>& families) {
  absl::StatusOr<std::vector<bench::FewShotRunSpec>> runs = bench::ParseFewShotSpec(absl::GetFlag(FLAGS_fewshot));
  if (!runs.ok()) return Fail(runs.status(), 2);
  std::vector<std::vector<bench::EpisodeRecord>> records;
  for (const bench::FewShotRunSpec& run : *runs) {
    absl::StatusOr<std::vector<bench::EpisodeRecord>> parsed = ReadEpisodes("--fewshot", run.dir);
    if (!parsed.ok()) return Fail(parsed.status(), 2);
    records.push_back(*std::move(parsed));
  }
  absl::StatusOr<bench::FewShotCurve> curve =
      bench::ComputeFewShot(*runs, records, absl::GetFlag(FLAGS_fewshot_config), families);
  if (!curve.ok()) return Fail(curve.status(), 2);
  if (absl::Status s = WriteText(out_dir / "fewshot.json", bench::FewShotToJson(*curve).dump(2) + "\n"); !s.ok())
    return Fail(s, 1);
  if (absl::Status s = WriteText(out_dir / "fewshot.md", bench::FewShotMarkdown(*curve)); !s.ok()) return Fail(s, 1);
  if (absl::Status s = bench::WriteFewShotChart(*curve, (out_dir / "fewshot_chart.png").string()); !s.ok())
    return Fail(s, 1);
  std::printf("%s\nwrote %s/{fewshot.json,fewshot.md,fewshot_chart.png}\n", bench::FewShotMarkdown(*curve).c_str(),
              out_dir.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  std::vector<std::string> args(argv, argv + argc);
  std::string command = absl::GetFlag(FLAGS_command);
  if (command.empty()) {
    std::vector<std::string> quoted;
    for (const std::string& a : args) quoted.push_back(Quote(a));
    command = absl::StrJoin(quoted, " ");
  }
  const std::filesystem::path out_dir(absl::GetFlag(FLAGS_out));
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return Fail(absl::InvalidArgumentError(absl::StrCat("--out: ", ec.message())), 2);

  std::vector<std::string> families =
      absl::StrSplit(absl::GetFlag(FLAGS_families), ',', absl::SkipWhitespace());
  if (families.empty()) return Fail(absl::InvalidArgumentError("--families: no family given"), 2);
  const std::string split = absl::GetFlag(FLAGS_split);
  if (split != "eval" && split != "train") {
    return Fail(absl::InvalidArgumentError(absl::StrCat("--split: '", split, "' (expected eval or train)")),
                2);
  }

  if (!absl::GetFlag(FLAGS_fewshot).empty()) return RunFewShot(out_dir, families);

  absl::StatusOr<std::unique_ptr<PhysicalBounds>> physical =
      PhysicalBounds::Create(absl::GetFlag(FLAGS_cell_file));
  if (!physical.ok()) return Fail(physical.status(), 2);

  bench::RunInfo run;
  run.command = command;
  run.split = split;
  run.families = families;
  run.concurrency = absl::GetFlag(FLAGS_concurrency);
  run.ablation_base = absl::GetFlag(FLAGS_ablation_base);
  run.host = absl::StrCat(std::thread::hardware_concurrency(), " cores");
  run.grounder = absl::GetFlag(FLAGS_grounder);
  run.grounder_config = absl::GetFlag(FLAGS_grounder_config);
  std::vector<bench::BenchConfig> configs;
  std::vector<bench::EpisodeRecord> records;

  const std::string from = absl::GetFlag(FLAGS_from);
  const std::string merge = absl::GetFlag(FLAGS_merge);
  if (!from.empty() && !merge.empty()) {
    return Fail(absl::InvalidArgumentError("--from and --merge: give one of them"), 2);
  }
  if (!merge.empty()) {
    std::vector<bench::BenchShard> shards;
    for (absl::string_view dir : absl::StrSplit(merge, ',', absl::SkipWhitespace())) {
      absl::StatusOr<bench::BenchShard> shard = bench::ReadBenchShard(std::string(dir));
      if (!shard.ok()) return Fail(shard.status(), 2);
      shards.push_back(*std::move(shard));
    }
    absl::StatusOr<bench::MergedRun> merged = bench::MergeShards(shards);
    if (!merged.ok()) return Fail(merged.status(), 2);
    run = std::move(merged->run);
    run.command = command;
    records = std::move(merged->records);
    for (bench::EpisodeRecord& r : records) {
      if (r.rounds_physical_bound > 0 && r.rounds_reach_bound > 0 && r.single_arm_steps > 0) continue;
      absl::StatusOr<EpisodeFacts> facts = (*physical)->Facts(r.family, r.seed, r.split);
      if (!facts.ok()) return Fail(facts.status(), 2);
      ApplyFacts(*facts, &r);
    }
    absl::StatusOr<std::vector<bench::BenchConfig>> named =
        ConfigsNamed(std::set<std::string>(run.configs.begin(), run.configs.end()), run.ablation_base);
    if (!named.ok()) return Fail(named.status(), 2);
    configs = *std::move(named);
    run.configs.clear();
    run.main_modes = 0;
    std::string lines;
    for (const bench::EpisodeRecord& r : records)
      absl::StrAppend(&lines, bench::EpisodeRecordToJson(r).dump(), "\n");
    if (absl::Status s = WriteText(out_dir / "episodes.jsonl", lines); !s.ok()) return Fail(s, 1);
  } else if (!from.empty()) {
    std::ifstream in(from);
    if (!in) return Fail(absl::InvalidArgumentError(absl::StrCat("--from: cannot read ", from)), 2);
    std::stringstream text;
    text << in.rdbuf();
    absl::StatusOr<std::vector<bench::EpisodeRecord>> parsed = bench::ParseEpisodeLines(text.str());
    if (!parsed.ok()) return Fail(parsed.status(), 2);
    records = *std::move(parsed);
    for (bench::EpisodeRecord& r : records) {
      if (r.rounds_physical_bound > 0 && r.rounds_reach_bound > 0 && r.single_arm_steps > 0) continue;
      absl::StatusOr<EpisodeFacts> facts = (*physical)->Facts(r.family, r.seed, r.split);
      if (!facts.ok()) return Fail(facts.status(), 2);
      ApplyFacts(*facts, &r);
    }
    const std::filesystem::path previous = std::filesystem::path(from).parent_path() / "summary.json";
    std::ifstream summary_in(previous);
    if (summary_in) {
      nlohmann::json old = nlohmann::json::parse(summary_in, nullptr, /*allow_exceptions=*/false);
      if (!old.is_discarded() && old.contains("run") && old["run"].is_object()) {
        const nlohmann::json& r = old["run"];
        run.command = r.value("command", run.command);
        run.split = r.value("split", run.split);
        run.families = r.value("families", run.families);
        run.seeds = r.value("seeds", run.seeds);
        run.concurrency = r.value("concurrency", run.concurrency);
        run.ablation_base = r.value("ablation_base", run.ablation_base);
        run.episodes_planned = r.value("episodes_planned", 0);
        run.stopped_early = r.value("stopped_early", false);
        run.wall_time_s = r.value("wall_time_s", 0.0);
        run.started_at = r.value("started_at", std::string());
        run.host = r.value("host", run.host);
        run.grounder = r.value("grounder", run.grounder);
        run.grounder_config = r.value("grounder_config", run.grounder_config);
      }
    }
    absl::StatusOr<std::vector<bench::BenchConfig>> named = ConfigsOf(records, run.ablation_base);
    if (!named.ok()) return Fail(named.status(), 2);
    configs = *std::move(named);
    if (run.seeds.empty()) {
      std::set<uint64_t> seeds;
      for (const bench::EpisodeRecord& r : records) seeds.insert(r.seed);
      run.seeds.assign(seeds.begin(), seeds.end());
    }
    // Records from before the grounder was recorded take the one --grounder names for the run.
    if (!absl::GetFlag(FLAGS_grounder).empty()) {
      for (bench::EpisodeRecord& r : records) {
        if (r.grounder.empty()) r.grounder = absl::GetFlag(FLAGS_grounder);
      }
    }
    if (run.grounder.empty()) {
      std::set<std::string> grounders;
      for (const bench::EpisodeRecord& r : records) grounders.insert(r.grounder);
      if (grounders.size() == 1) run.grounder = *grounders.begin();
    }
    run.reaggregated = true;
    run.episodes_run = static_cast<int>(records.size());
    if (run.episodes_planned == 0) run.episodes_planned = run.episodes_run;
    // Rewritten through EpisodeRecordToJson, so an older file comes out in the current (compact) form.
    std::string lines;
    for (const bench::EpisodeRecord& r : records)
      absl::StrAppend(&lines, bench::EpisodeRecordToJson(r).dump(), "\n");
    if (absl::Status s = WriteText(out_dir / "episodes.jsonl", lines); !s.ok()) return Fail(s, 1);
  } else {
    absl::StatusOr<std::vector<uint64_t>> seeds = Seeds();
    if (!seeds.ok()) return Fail(seeds.status(), 2);
    run.seeds = *seeds;
    absl::StatusOr<std::vector<bench::BenchConfig>> main = bench::ParseMainModes(absl::GetFlag(FLAGS_modes));
    if (!main.ok()) return Fail(main.status(), 2);
    absl::StatusOr<std::vector<bench::BenchConfig>> ablations =
        bench::ParseAblations(absl::GetFlag(FLAGS_ablations), run.ablation_base);
    if (!ablations.ok()) return Fail(ablations.status(), 2);
    configs = *main;
    configs.insert(configs.end(), ablations->begin(), ablations->end());

    const absl::Time start = absl::Now();
    run.started_at = absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", start, absl::UTCTimeZone());
    bench::EpisodeClient::Options client_options;
    client_options.address = absl::GetFlag(FLAGS_address);
    client_options.deadline_s = absl::GetFlag(FLAGS_deadline_s);
    client_options.max_rounds = absl::GetFlag(FLAGS_max_rounds);
    client_options.max_retries = absl::GetFlag(FLAGS_max_retries);
    client_options.request_id_prefix = absl::StrCat("bench-", absl::ToUnixMillis(start), "-");
    absl::StatusOr<std::unique_ptr<bench::EpisodeClient>> client =
        bench::EpisodeClient::Create(client_options);
    if (!client.ok()) return Fail(client.status(), 2);

    const std::vector<bench::EpisodeSpec> plan = bench::PlanEpisodes(configs, families, run.seeds, split);
    run.episodes_planned = static_cast<int>(plan.size());
    for (const bench::EpisodeSpec& spec : plan) {
      if (absl::StatusOr<EpisodeFacts> facts = (*physical)->Facts(spec.family, spec.seed, spec.split);
          !facts.ok())
        return Fail(facts.status(), 2);
    }
    std::vector<std::string> order;
    for (const bench::BenchConfig& c : configs) order.push_back(c.name);
    std::map<std::string, Running> running;
    std::ofstream live(out_dir / "episodes.jsonl", std::ios::trunc);
    auto progress = [&](int done, int total, const bench::EpisodeRecord& r) {
      Running& s = running[r.config];
      ++s.done;
      if (r.Success()) ++s.successes;
      s.reward += r.PartialReward();
      if (r.finished) {
        ++s.finished;
        s.rounds += r.rounds;
        s.bound += r.rounds_lower_bound;
      }
      live << bench::EpisodeRecordToJson(r).dump() << "\n";
      live.flush();
      std::printf("%s\n", Progress(done, total, absl::Now() - start, r, order, running).c_str());
      std::fflush(stdout);
    };
    bench::BenchRunner::Options runner_options;
    runner_options.concurrency = run.concurrency;
    const double budget = absl::GetFlag(FLAGS_time_budget_s);
    if (budget > 0) runner_options.time_budget = absl::Seconds(budget);
    runner_options.interrupt = &g_interrupted;
    absl::StatusOr<std::unique_ptr<bench::BenchRunner>> runner = bench::BenchRunner::Create(
        runner_options,
        [&](const bench::EpisodeSpec& spec) {
          bench::EpisodeRecord record = (*client)->Run(spec);
          record.grounder = run.grounder;
          ApplyFacts((*physical)->Facts(spec.family, spec.seed, spec.split).value_or(EpisodeFacts{}), &record);
          return record;
        },
        progress);
    if (!runner.ok()) return Fail(runner.status(), 2);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    std::printf(
        "exs2d_bench: %zu episodes (%zu configurations x %zu families x %zu seeds, split %s) at "
        "concurrency %d against %s\n",
        plan.size(), configs.size(), families.size(), run.seeds.size(), split.c_str(), run.concurrency,
        client_options.address.c_str());
    std::fflush(stdout);
    const std::string load_at_start = LoadAverage();
    bench::BenchRunner::Result result = (*runner)->Run(plan);
    run.wall_time_s = absl::ToDoubleSeconds(absl::Now() - start);
    run.host = absl::StrCat(run.host, "; 1-min load average ", load_at_start, " at start, ", LoadAverage(),
                            " at end");
    run.stopped_early = result.stopped_early;
    run.episodes_run = static_cast<int>(result.records.size());
    records = std::move(result.records);
    live.close();
    // Rewritten in plan order so that two runs of the same command diff cleanly.
    std::string lines;
    for (const bench::EpisodeRecord& r : records)
      absl::StrAppend(&lines, bench::EpisodeRecordToJson(r).dump(), "\n");
    if (absl::Status s = WriteText(out_dir / "episodes.jsonl", lines); !s.ok()) return Fail(s, 1);
  }
  for (const bench::BenchConfig& c : configs) {
    run.configs.push_back(c.name);
    if (c.role == bench::ConfigRole::kMainMode) ++run.main_modes;
  }

  const bench::Summary summary = bench::Summarize(records, configs, run.families);
  const std::vector<bench::TargetResult> targets = bench::CheckTargets(summary, run);
  std::optional<bench::OracleRow> oracle;
  if (const std::string oracle_from = absl::GetFlag(FLAGS_oracle_from); !oracle_from.empty()) {
    absl::StatusOr<bench::OracleRow> row = LoadOracleRow(oracle_from, run);
    if (!row.ok()) return Fail(row.status(), 2);
    oracle = *std::move(row);
  }
  if (absl::Status s = WriteText(out_dir / "summary.json",
                                 bench::SummaryToJson(summary, targets, run, oracle).dump(2) + "\n");
      !s.ok()) {
    return Fail(s, 1);
  }
  if (absl::Status s =
          WriteText(out_dir / "report.md", bench::RenderMarkdownReport(summary, targets, run, oracle));
      !s.ok()) {
    return Fail(s, 1);
  }
  const std::string title = absl::StrFormat("Rounds per family (%s split, %d episodes per family)", run.split,
                                            run.episodes_per_family());
  if (!summary.configs.empty()) {
    if (absl::Status s = bench::WriteRoundsChart(summary, title, (out_dir / "rounds_chart.png").string());
        !s.ok()) {
      return Fail(s, 1);
    }
  }

  std::printf("\ngrounder %s\n%-22s %8s %9s %8s %8s %8s %9s %10s\n",
              run.grounder.empty() ? "not recorded" : run.grounder.c_str(), "configuration", "SR", "strict %",
              "Steps", "rounds", "reward", "bound", "Cost (m)");
  for (const bench::ConfigSummary& c : summary.configs) {
    std::printf("%-22s %8.2f %9.2f %8.2f %8.2f %8.3f %9.2f %10.2f\n", c.config.name.c_str(), c.macro.sr_paper,
                c.macro.success_rate_pct, c.macro.mean_paper_steps, c.macro.mean_rounds, c.macro.mean_reward,
                c.macro.mean_lower_bound, c.macro.mean_cost_m);
  }
  bool any_fail = false;
  std::printf("\n");
  for (const bench::TargetResult& t : targets) {
    any_fail = any_fail || t.verdict == bench::Verdict::kFail;
    std::printf("%-13s %-22s %s\n", bench::VerdictName(t.verdict).c_str(), t.id.c_str(), t.measured.c_str());
  }
  std::printf("\nwrote %s/{episodes.jsonl,summary.json,report.md,rounds_chart.png}\n",
              out_dir.string().c_str());
  int finished = 0;
  for (const bench::EpisodeRecord& r : records) finished += r.finished ? 1 : 0;
  if (finished == 0) {
    std::fprintf(stderr, "exs2d_bench: no episode finished\n");
    return 1;
  }
  return absl::GetFlag(FLAGS_fail_on_targets) && any_fail ? 3 : 0;
}
