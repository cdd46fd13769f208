#include "tools/bench/target_check.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace exs2d::bench {
namespace {

std::string MissingConfigs(const Summary& summary, const std::vector<std::string>& needed) {
  std::vector<std::string> missing;
  for (const std::string& name : needed) {
    if (summary.Find(name) == nullptr) missing.push_back(name);
  }
  if (missing.empty()) return "";
  return absl::StrCat("not run: ", absl::StrJoin(missing, ", "), " (no episodes)");
}

// "3 episodes failed: grasp failed (2), ..." for the most frequent reasons.
std::string TopFailureReasons(const GroupStats& g, size_t limit) {
  if (g.failure_reasons.empty()) return "";
  std::vector<std::string> parts;
  for (size_t i = 0; i < std::min(limit, g.failure_reasons.size()); ++i) {
    parts.push_back(absl::StrCat("\"", g.failure_reasons[i].first, "\" (", g.failure_reasons[i].second, ")"));
  }
  return absl::StrCat(g.episodes - g.successes, " of ", g.episodes, " ", g.config,
                      " episodes below reward 0.99; most frequent reasons: ", absl::StrJoin(parts, ", "));
}

TargetResult RoundsVsBound(const Summary& summary) {
  TargetResult t;
  t.id = "rounds_vs_bound";
  t.target = absl::StrFormat(
      "dual_optimal macro Steps <= %.2f x macro rounds lower bound (the physical limit of two arms: each "
      "arm's reach counted; DAG-only bound beside it), over successful episodes",
      kBoundTolerance);
  t.why = MissingConfigs(summary, {std::string(kDualOptimal)});
  if (!t.why.empty()) return t;
  const ConfigSummary& optimal = *summary.Find(std::string(kDualOptimal));
  if (optimal.macro.success_families == 0) {
    t.why = "no successful dual_optimal episode with a rounds lower bound";
    return t;
  }
  const bool physical = optimal.macro.success_physical;
  const double dag_ratio = optimal.macro.success_mean_rounds / optimal.macro.success_mean_lower_bound;
  const double ratio =
      physical ? optimal.macro.success_mean_rounds / optimal.macro.success_mean_physical_bound : dag_ratio;
  if (physical) {
    t.measured = absl::StrFormat(
        "%.2f Steps vs physical bound %.2f: %.3f x over %d successful episodes (%.0f%% at it); against the "
        "DAG-only bound %.2f: %.3f x",
        optimal.macro.success_mean_rounds, optimal.macro.success_mean_physical_bound, ratio,
        optimal.pooled.success_bounded, 100.0 * optimal.pooled.at_physical_bound_fraction,
        optimal.macro.success_mean_lower_bound, dag_ratio);
  } else {
    t.measured = absl::StrFormat(
        "%.2f Steps vs DAG-only bound %.2f: %.3f x over %d successful episodes (all finished episodes: %.2f "
        "vs %.2f, %.0f%% at the bound); no physical bound in the records",
        optimal.macro.success_mean_rounds, optimal.macro.success_mean_lower_bound, ratio,
        optimal.pooled.success_bounded, optimal.macro.mean_rounds, optimal.macro.mean_lower_bound,
        100.0 * optimal.pooled.at_bound_fraction);
  }
  t.verdict = ratio <= kBoundTolerance ? Verdict::kPass : Verdict::kFail;
  if (optimal.macro.success_families < static_cast<int>(summary.families.size())) {
    t.why = absl::StrCat("only ", optimal.macro.success_families, " of ", summary.families.size(),
                         " families have a successful episode. ");
  }
  if (t.verdict == Verdict::kFail) {
    std::vector<std::string> over;
    for (const GroupStats& g : optimal.families) {
      const double over_bound = physical ? g.success_rounds_over_physical_bound : g.success_rounds_over_bound;
      if (g.success_bounded == 0 || over_bound <= kBoundTolerance) continue;
      over.push_back(absl::StrFormat(
          "%s %.2f x (%.0f%% at the bound; per episode %.2f single-arm fallback rounds, %.2f retries)",
          g.family, over_bound, 100.0 * (physical ? g.at_physical_bound_fraction : g.at_bound_fraction),
          g.mean_fallback_rounds, g.mean_retries));
    }
    absl::StrAppend(&t.why, "over the bound: ",
                    over.empty() ? "no single family (the macro-average is)" : absl::StrJoin(over, "; "));
    if (optimal.pooled.mean_fallback_rounds > 0.0) {
      absl::StrAppend(&t.why, ". Fallback rounds (no feasible pair) add rounds the bound does not count");
    }
    if (optimal.pooled.mean_retries > 0.0) {
      absl::StrAppend(&t.why, ". Retried subtasks add rounds the bound does not count");
    }
  }
  return t;
}

TargetResult RoundsVsSequential(const Summary& summary) {
  TargetResult t;
  t.id = "rounds_vs_sequential";
  const double limit = kBoundTolerance * kExpectedSequentialRatio;
  t.target = absl::StrFormat(
      "dual_optimal macro Steps <= %.3f x sequential (about %.2f x, +5%%), over successful episodes", limit,
      kExpectedSequentialRatio);
  t.why = MissingConfigs(summary, {std::string(kDualOptimal), std::string(kSequential)});
  if (!t.why.empty()) return t;
  const ConfigSummary& optimal = *summary.Find(std::string(kDualOptimal));
  const ConfigSummary& sequential = *summary.Find(std::string(kSequential));
  if (sequential.macro.success_families == 0 || optimal.macro.success_families == 0) {
    t.why = "no successful sequential or dual_optimal episode";
    return t;
  }
  const double ratio = optimal.macro.success_mean_rounds / sequential.macro.success_mean_rounds;
  t.measured = absl::StrFormat(
      "%.2f vs %.2f Steps: %.3f x (%.1f%% fewer); all finished episodes: %.2f vs %.2f (%.3f x)",
      optimal.macro.success_mean_rounds, sequential.macro.success_mean_rounds, ratio, 100.0 * (1.0 - ratio),
      optimal.macro.mean_rounds, sequential.macro.mean_rounds,
      sequential.macro.mean_rounds > 0 ? optimal.macro.mean_rounds / sequential.macro.mean_rounds : 0.0);
  t.verdict = ratio <= limit ? Verdict::kPass : Verdict::kFail;
  if (t.verdict == Verdict::kFail) {
    const bool physical = optimal.macro.success_physical;
    const double bound =
        physical ? optimal.macro.success_mean_physical_bound : optimal.macro.success_mean_lower_bound;
    const double bound_ratio = bound / sequential.macro.success_mean_rounds;
    t.why =
        absl::StrFormat("the %s rounds lower bound itself is %.3f x the sequential Steps on these episodes",
                        physical ? "physical" : "DAG-only", bound_ratio);
    if (physical) {
      absl::StrAppend(
          &t.why,
          absl::StrFormat(" (the DAG-only bound %.3f x: where only one arm reaches a zone, or a "
                          "subtask needs a handoff, two arms cannot halve the rounds)",
                          optimal.macro.success_mean_lower_bound / sequential.macro.success_mean_rounds));
    }
    if (bound_ratio > limit) {
      absl::StrAppend(
          &t.why,
          ", above the target: these scenes do not allow 0.57 x (ceil(N/2)/N is above 0.57 for odd N, "
          "chains force extra rounds, and subtasks only one arm reaches or that need a handoff cannot be "
          "shared)");
    } else {
      absl::StrAppend(&t.why, absl::StrFormat(", so the shortfall is dual_optimal's distance to its bound "
                                              "(%.3f x the bound)",
                                              optimal.macro.success_mean_rounds / bound));
    }
  }
  return t;
}

TargetResult PaperGreedy(const Summary& summary) {
  TargetResult t;
  t.id = "paper_greedy";
  t.target = "dual_paper_greedy beside dual_optimal (no target of its own)";
  t.why = MissingConfigs(summary, {std::string(kDualPaperGreedy)});
  if (!t.why.empty()) return t;
  const ConfigSummary& greedy = *summary.Find(std::string(kDualPaperGreedy));
  t.verdict = Verdict::kInfo;
  t.measured =
      absl::StrFormat("%.2f Steps, strict success %.1f%%", greedy.macro.mean_rounds, greedy.macro.success_rate_pct);
  if (greedy.macro.mean_lower_bound > 0.0) {
    absl::StrAppend(&t.measured, absl::StrFormat(", %.3f x its bound",
                                                 greedy.macro.mean_rounds / greedy.macro.mean_lower_bound));
  }
  const ConfigSummary* sequential = summary.Find(std::string(kSequential));
  if (sequential != nullptr && sequential->macro.mean_rounds > 0.0) {
    absl::StrAppend(&t.measured, absl::StrFormat(", %.3f x sequential",
                                                 greedy.macro.mean_rounds / sequential->macro.mean_rounds));
  }
  const ConfigSummary* optimal = summary.Find(std::string(kDualOptimal));
  if (optimal != nullptr && optimal->macro.mean_rounds > 0.0) {
    absl::StrAppend(&t.measured, absl::StrFormat(", %.3f x dual_optimal",
                                                 greedy.macro.mean_rounds / optimal->macro.mean_rounds));
  }
  return t;
}

TargetResult SuccessRate(const Summary& summary, absl::string_view dual) {
  TargetResult t;
  t.id = absl::StrCat("sr_", dual);
  t.target =
      absl::StrFormat("%s macro strict success >= sequential macro strict success - %.0f point", dual, kSuccessRateMarginPoints);
  t.why = MissingConfigs(summary, {std::string(dual), std::string(kSequential)});
  if (!t.why.empty()) return t;
  const ConfigSummary& d = *summary.Find(std::string(dual));
  const ConfigSummary& s = *summary.Find(std::string(kSequential));
  const double delta = d.macro.success_rate_pct - s.macro.success_rate_pct;
  t.measured =
      absl::StrFormat("%.1f%% vs %.1f%% (%+.1f points); mean reward %.3f vs %.3f", d.macro.success_rate_pct,
                      s.macro.success_rate_pct, delta, d.macro.mean_reward, s.macro.mean_reward);
  t.verdict = delta >= -kSuccessRateMarginPoints ? Verdict::kPass : Verdict::kFail;
  if (t.verdict == Verdict::kFail) {
    std::vector<std::string> worse;
    for (const GroupStats& g : d.families) {
      const GroupStats* base = summary.Find(std::string(kSequential), g.family);
      if (base == nullptr || g.success_rate_pct >= base->success_rate_pct) continue;
      worse.push_back(
          absl::StrFormat("%s %.1f%% vs %.1f%%", g.family, g.success_rate_pct, base->success_rate_pct));
    }
    t.why = absl::StrCat("lower strict success in ", worse.empty() ? "no single family" : absl::StrJoin(worse, ", "));
    const std::string reasons = TopFailureReasons(d.pooled, 3);
    if (!reasons.empty()) absl::StrAppend(&t.why, ". ", reasons);
  }
  return t;
}

TargetResult Overhead(const Summary& summary, const RunInfo& run) {
  TargetResult t;
  t.id = "overhead_p50";
  t.target = absl::StrFormat(
      "dual_optimal per-round overhead p50 <= %.0f ms, overhead = (capture + describe + generate + ground + "
      "plan) "
      "/ rounds",
      kOverheadP50BudgetMs);
  t.why = MissingConfigs(summary, {std::string(kDualOptimal)});
  if (!t.why.empty()) return t;
  const GroupStats& g = summary.Find(std::string(kDualOptimal))->pooled;
  if (g.overhead_samples == 0) {
    t.why = "no dual_optimal episode executed a round";
    return t;
  }
  std::vector<std::string> stages;
  std::string largest;
  double largest_ms = -1.0;
  for (const std::string& stage : OverheadStageNames()) {
    auto it = g.stage_ms_per_round.find(stage);
    const double ms = it == g.stage_ms_per_round.end() ? 0.0 : it->second;
    stages.push_back(absl::StrFormat("%s %.1f", stage, ms));
    if (ms > largest_ms) {
      largest_ms = ms;
      largest = stage;
    }
  }
  t.measured =
      absl::StrFormat("p50 %.1f ms, p90 %.1f ms over %d episodes (wall-based p50 %.1f ms)", g.overhead_p50_ms,
                      g.overhead_p90_ms, g.overhead_samples, g.wall_overhead_p50_ms);
  t.verdict = g.overhead_p50_ms <= kOverheadP50BudgetMs ? Verdict::kPass : Verdict::kFail;
  const std::string breakdown = absl::StrCat("mean ms per round: ", absl::StrJoin(stages, ", "));
  t.why = t.verdict == Verdict::kFail
              ? absl::StrFormat("%s dominates (%.1f ms per round); %s", largest, largest_ms, breakdown)
              : breakdown;
  if (run.concurrency > 1) {
    absl::StrAppend(&t.why,
                    absl::StrFormat("; measured with %d episodes in flight, so the stages share the CPU "
                                    "with other episodes' physics and rendering",
                                    run.concurrency));
  }
  if (t.verdict == Verdict::kFail && !run.host.empty()) {
    absl::StrAppend(&t.why, "; host: ", run.host, " (anything else running there slows every stage)");
  }
  return t;
}

TargetResult RunTime(const RunInfo& run) {
  TargetResult t;
  t.id = "run_time";
  const int default_episodes = kDefaultFamilyCount * kDefaultEpisodesPerFamily * kDefaultMainModeCount;
  t.target =
      absl::StrFormat("default run (%d episodes) within %.0f min", default_episodes, kDefaultRunBudgetS / 60);
  if (run.episodes_run == 0) {
    t.why = "no episode ran";
    return t;
  }
  if (run.wall_time_s <= 0.0) {
    t.why = "the run's wall time is unknown (re-aggregated without its summary.json)";
    return t;
  }
  const bool is_default = run.episodes_run == default_episodes && run.main_modes == kDefaultMainModeCount &&
                          run.configs.size() == static_cast<size_t>(kDefaultMainModeCount) &&
                          !run.stopped_early;
  const double projected =
      is_default ? run.wall_time_s : run.wall_time_s * default_episodes / run.episodes_run;
  t.measured = absl::StrFormat("%d episodes in %.1f min at concurrency %d", run.episodes_run,
                               run.wall_time_s / 60, run.concurrency);
  if (!is_default) {
    absl::StrAppend(&t.measured,
                    absl::StrFormat("; scaled to %d episodes: %.1f min", default_episodes, projected / 60));
  }
  t.verdict = projected <= kDefaultRunBudgetS ? Verdict::kPass : Verdict::kFail;
  if (!is_default) t.why = "not the default run: the verdict is on the scaled time";
  if (t.verdict == Verdict::kFail) {
    absl::StrAppend(
        &t.why, t.why.empty() ? "" : "; ",
        absl::StrFormat("%.1f s per episode at concurrency %d; the simulated arm motion (execute) and "
                        "the two shared cores bound the throughput",
                        run.wall_time_s * run.concurrency / run.episodes_run, run.concurrency));
  }
  return t;
}

}  // namespace

std::string VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kPass:
      return "PASS";
    case Verdict::kFail:
      return "FAIL";
    case Verdict::kNotMeasured:
      return "NOT MEASURED";
    case Verdict::kInfo:
      return "INFO";
  }
  return "UNKNOWN";
}

std::vector<TargetResult> CheckTargets(const Summary& summary, const RunInfo& run) {
  return {RoundsVsBound(summary),
          RoundsVsSequential(summary),
          PaperGreedy(summary),
          SuccessRate(summary, kDualOptimal),
          SuccessRate(summary, kDualPaperGreedy),
          Overhead(summary, run),
          RunTime(run)};
}

std::string TargetConditionsNote(const RunInfo& run) {
  std::vector<std::string> differences;
  if (run.split != "eval") differences.push_back(absl::StrCat("split ", run.split, " instead of eval"));
  if (run.episodes_per_family() != kDefaultEpisodesPerFamily) {
    differences.push_back(absl::StrCat(run.episodes_per_family(), " episodes per family instead of ",
                                       kDefaultEpisodesPerFamily));
  }
  if (run.families.size() != static_cast<size_t>(kDefaultFamilyCount)) {
    differences.push_back(absl::StrCat(run.families.size(), " families instead of ", kDefaultFamilyCount));
  }
  if (run.stopped_early) {
    differences.push_back(
        absl::StrCat("stopped early after ", run.episodes_run, " of ", run.episodes_planned, " episodes"));
  }
  if (differences.empty()) return "";
  return absl::StrCat("The targets are defined on the evaluation split with ", kDefaultEpisodesPerFamily,
                      " episodes for each of the ", kDefaultFamilyCount, " families; this run differs (",
                      absl::StrJoin(differences, "; "), "), so its verdicts are indicative only.");
}

}  // namespace exs2d::bench
