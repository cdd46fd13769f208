#include "tools/bench/markdown_report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"

namespace exs2d::bench {
namespace {

std::string Cell(const std::string& text) {
  return absl::StrReplaceAll(text, {{"|", "\\|"}, {"\n", " "}, {"\r", " "}});
}

std::string SeedsText(const std::vector<uint64_t>& seeds) {
  if (seeds.empty()) return "none";
  bool consecutive = true;
  for (size_t i = 1; i < seeds.size(); ++i) consecutive = consecutive && seeds[i] == seeds[i - 1] + 1;
  if (consecutive && seeds.size() > 2) return absl::StrCat(seeds.front(), "..", seeds.back());
  return absl::StrJoin(seeds, ",");
}

std::string Fixed(double value, int digits) { return absl::StrFormat("%.*f", digits, value); }

// "+1.25" / "-0.40", and "+0.00" rather than "-0.00" for a difference that rounds to zero.
std::string Signed(double value) { return absl::StrFormat("%+.2f", std::abs(value) < 0.005 ? 0.0 : value); }

void AppendTableOne(const Summary& summary, std::string* out) {
  absl::StrAppend(out, "## Table I: SR (%) and Steps per family\n\n| Method |");
  for (const std::string& family : summary.families)
    absl::StrAppend(out, " ", FamilyLabel(family), " SR | Steps |");
  absl::StrAppend(out, " Avg SR | Avg Steps |\n|---|");
  for (size_t i = 0; i < summary.families.size(); ++i) absl::StrAppend(out, "---:|---:|");
  absl::StrAppend(out, "---:|---:|\n");
  auto paper_row = [&](const char* name, double sr, double steps) {
    absl::StrAppend(out, "| ", name, " |");
    for (size_t i = 0; i < summary.families.size(); ++i) absl::StrAppend(out, " n/a | n/a |");
    absl::StrAppend(out, " ", Fixed(sr, 2), " | ", Fixed(steps, 2), " |\n");
  };
  paper_row("single-arm CLIPort (paper)", kPaperSingleArmSuccessRate, kPaperSingleArmSteps);
  paper_row("ExS2D (paper)", kPaperExs2dSuccessRate, kPaperExs2dSteps);
  const ConfigSummary* bound_source = nullptr;
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role != ConfigRole::kMainMode) continue;
    if (c.config.mode == ExecutionMode::kDual && (bound_source == nullptr || c.config.name == kDualOptimal)) {
      bound_source = &c;
    }
    absl::StrAppend(out, "| ", c.config.label, " |");
    for (const std::string& family : summary.families) {
      const GroupStats* g = summary.Find(c.config.name, family);
      if (g == nullptr) {
        absl::StrAppend(out, " - | - |");
      } else {
        absl::StrAppend(out, " ", Fixed(g->success_rate_pct, 1), " | ",
                        g->finished > 0 ? Fixed(g->mean_rounds, 2) : "-", " |");
      }
    }
    absl::StrAppend(out, " ", Fixed(c.macro.success_rate_pct, 2), " | ", Fixed(c.macro.mean_rounds, 2),
                    " |\n");
  }
  if (bound_source != nullptr) {
    absl::StrAppend(out, "| rounds lower bound, DAG only (two arms that reach everything) |");
    for (const std::string& family : summary.families) {
      const GroupStats* g = summary.Find(bound_source->config.name, family);
      absl::StrAppend(out, " | ",
                      g != nullptr && g->mean_lower_bound > 0 ? Fixed(g->mean_lower_bound, 2) : "-", " |");
    }
    absl::StrAppend(out, " | ", Fixed(bound_source->macro.mean_lower_bound, 2), " |\n");
    if (bound_source->macro.mean_physical_bound > 0) {
      absl::StrAppend(out, "| rounds lower bound, physical (each arm's reach, handoffs) |");
      for (const std::string& family : summary.families) {
        const GroupStats* g = summary.Find(bound_source->config.name, family);
        absl::StrAppend(out, " | ",
                        g != nullptr && g->mean_physical_bound > 0 ? Fixed(g->mean_physical_bound, 2) : "-",
                        " |");
      }
      absl::StrAppend(out, " | ", Fixed(bound_source->macro.mean_physical_bound, 2), " |\n");
    }
  }
  absl::StrAppend(
      out,
      "\nThe paper rows are its published averages (arXiv 2606.19897: Steps 2.86 vs 6.27 for "
      "single-arm CLIPort, SR 87.36 vs 88.57). Its per-family numbers were not retrievable (only the "
      "abstract and the start of the introduction could be read), hence n/a. The paper's scenes, "
      "models and step definition are its own; ours are DESIGN §5 families run through our services, "
      "so the comparison is of trends, not of identical experiments.\n\n");
}

void AppendRewardTable(const Summary& summary, std::string* out) {
  absl::StrAppend(out, "### Mean reward and Cost (m) per family\n\n| Method |");
  for (const std::string& family : summary.families) {
    absl::StrAppend(out, " ", FamilyLabel(family), " reward | Cost |");
  }
  absl::StrAppend(out, " Avg reward | Avg Cost |\n|---|");
  for (size_t i = 0; i < summary.families.size(); ++i) absl::StrAppend(out, "---:|---:|");
  absl::StrAppend(out, "---:|---:|\n");
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role != ConfigRole::kMainMode) continue;
    absl::StrAppend(out, "| ", c.config.label, " |");
    for (const std::string& family : summary.families) {
      const GroupStats* g = summary.Find(c.config.name, family);
      if (g == nullptr) {
        absl::StrAppend(out, " - | - |");
      } else {
        absl::StrAppend(out, " ", Fixed(g->mean_reward, 3), " | ", Fixed(g->mean_cost_m, 2), " |");
      }
    }
    absl::StrAppend(out, " ", Fixed(c.macro.mean_reward, 3), " | ", Fixed(c.macro.mean_cost_m, 2), " |\n");
  }
  absl::StrAppend(out,
                  "\nCost is the paper's: the summed end-effector travel to the action targets, meters "
                  "(TaskMetrics.cost_m). Reward is the Ravens-style partial-credit reward in [0, 1].\n\n");
}

void AppendSuccessSteps(const Summary& summary, std::string* out) {
  absl::StrAppend(
      out,
      "### Steps and bound over successful episodes\n\nA failed episode can stop early, below its "
      "bound, so the rounds targets compare successful episodes only (Steps / DAG-only bound / physical "
      "bound, episodes). The DAG-only bound is the orchestrator's (count and precedence of the generated "
      "subtasks, as if both arms reached everything); the physical bound adds which arm reaches each "
      "ground-truth pick and place from its park configuration (a subtask only one arm reaches is that "
      "arm's; a pick and a place on opposite sides take two actions), computed by the bench from the "
      "episode's seed (tools/bench/physical_bound.h).\n\n"
      "| Method |");
  for (const std::string& family : summary.families) absl::StrAppend(out, " ", FamilyLabel(family), " |");
  absl::StrAppend(out, " macro-average |\n|---|");
  for (size_t i = 0; i <= summary.families.size(); ++i) absl::StrAppend(out, "---:|");
  absl::StrAppend(out, "\n");
  for (const ConfigSummary& c : summary.configs) {
    absl::StrAppend(out, "| ", c.config.label, " |");
    for (const std::string& family : summary.families) {
      const GroupStats* g = summary.Find(c.config.name, family);
      if (g == nullptr || g->success_bounded == 0) {
        absl::StrAppend(out, " - |");
      } else {
        absl::StrAppend(
            out,
            absl::StrFormat(" %.2f / %.2f / %s (%d) |", g->success_mean_rounds, g->success_mean_lower_bound,
                            g->success_physical ? Fixed(g->success_mean_physical_bound, 2) : std::string("-"),
                            g->success_bounded));
      }
    }
    if (c.macro.success_families == 0) {
      absl::StrAppend(out, " - |\n");
    } else {
      absl::StrAppend(
          out,
          absl::StrFormat(
              " %.2f / %.2f / %s |\n", c.macro.success_mean_rounds, c.macro.success_mean_lower_bound,
              c.macro.success_physical ? Fixed(c.macro.success_mean_physical_bound, 2) : std::string("-")));
    }
  }
  absl::StrAppend(out, "\n");
}

void AppendTableTwo(const Summary& summary, const RunInfo& run, std::string* out) {
  absl::StrAppend(out, "## Table II: ablations, SR (%) and Cost (m), macro-average\n\n");
  std::vector<const ConfigSummary*> ablations;
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role == ConfigRole::kAblation) ablations.push_back(&c);
  }
  if (ablations.empty()) {
    absl::StrAppend(out,
                    "No ablation was run (`--ablations=table2` runs the four of the paper's Table II).\n\n");
    return;
  }
  // The full system the ablations start from (--ablation_base).
  const std::string base_name = run.ablation_base.empty() ? std::string(kDualOptimal) : run.ablation_base;
  const ConfigSummary* full = summary.Find(base_name);
  absl::StrAppend(out,
                  "| Variant | allocation | mask | infer_precedence | SR | mean reward | Steps | Cost (m) | "
                  "SR vs full | Cost vs full | paper SR | paper Cost |\n"
                  "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto row = [&](const ConfigSummary& c, bool is_full) {
    absl::StrAppend(out, "| ", is_full ? absl::StrCat("full: ", c.config.label) : c.config.label, " | ",
                    AllocationModeName(c.config.allocation), " | ", MaskModeName(c.config.mask), " | ",
                    c.config.infer_precedence ? "true" : "false", " | ", Fixed(c.macro.success_rate_pct, 2),
                    " | ", Fixed(c.macro.mean_reward, 3), " | ", Fixed(c.macro.mean_rounds, 2), " | ",
                    Fixed(c.macro.mean_cost_m, 2), " | ");
    if (is_full || full == nullptr) {
      absl::StrAppend(out, "- | - |");
    } else {
      absl::StrAppend(out, absl::StrCat(Signed(c.macro.success_rate_pct - full->macro.success_rate_pct),
                                        " | ", Signed(c.macro.mean_cost_m - full->macro.mean_cost_m), " |"));
    }
    absl::StrAppend(out, " n/a | n/a |\n");
  };
  if (full != nullptr) row(*full, true);
  for (const ConfigSummary* c : ablations) row(*c, false);
  if (full == nullptr) {
    absl::StrAppend(out, "\nThe full system (", base_name, ") was not run, so no difference is shown.\n");
  }
  absl::StrAppend(
      out,
      "\nNo mask = mask_mode NONE (the Q-maps see the whole observation); fixed mask = FIXED (a fixed "
      "square around the detection, no refinement); no precedence reasoning = allocation "
      "NO_PRECEDENCE (pairs are formed without the DAG levels); fixed allocation = FIXED (each "
      "subtask to the arm on its side). `infer_precedence` (a separate row when run) switches the "
      "subtask generator's precedence reasoner on instead of the plan's own precedence. The paper's "
      "Table II numbers were not retrievable, hence n/a.\n\n");
}

void AppendTargets(const std::vector<TargetResult>& targets, const RunInfo& run, std::string* out) {
  absl::StrAppend(out, "## Targets (issue 8)\n\n");
  const std::string note = TargetConditionsNote(run);
  if (!note.empty()) absl::StrAppend(out, "**Note:** ", note, "\n\n");
  absl::StrAppend(out, "| Target | Required | Measured | Verdict | Why / detail |\n|---|---|---|---|---|\n");
  for (const TargetResult& t : targets) {
    absl::StrAppend(out, "| ", t.id, " | ", Cell(t.target), " | ",
                    Cell(t.measured.empty() ? "-" : t.measured), " | **", VerdictName(t.verdict), "** | ",
                    Cell(t.why.empty() ? "-" : t.why), " |\n");
  }
  absl::StrAppend(out, "\n");
}

void AppendOverhead(const Summary& summary, std::string* out) {
  absl::StrAppend(
      out,
      "## Per-round overhead (ms)\n\nOverhead = (capture + describe + generate + ground + plan) / "
      "rounds per episode: every closed-loop stage except arm motion (execute) and simulation scoring "
      "(evaluate); capture and describe run after every round (the closed loop re-observes), generate once "
      "per task (and per replan), amortised over its rounds. The wall-based figure is (wall - execute - "
      "evaluate) / rounds, which also counts the "
      "simulated world's creation and reset, task-store writes and event streaming. Percentiles are "
      "over episodes; stage columns are means per round.\n\n"
      "| Configuration | episodes | p50 | p90 | wall-based p50 |");
  for (const std::string& stage : StageNames()) absl::StrAppend(out, " ", stage, " |");
  absl::StrAppend(out, " mean wall s | mean motion s |\n|---|---:|---:|---:|---:|");
  for (size_t i = 0; i < StageNames().size(); ++i) absl::StrAppend(out, "---:|");
  absl::StrAppend(out, "---:|---:|\n");
  for (const ConfigSummary& c : summary.configs) {
    const GroupStats& g = c.pooled;
    absl::StrAppend(out, "| ", c.config.name, " | ", g.overhead_samples, " | ", Fixed(g.overhead_p50_ms, 1),
                    " | ", Fixed(g.overhead_p90_ms, 1), " | ", Fixed(g.wall_overhead_p50_ms, 1), " |");
    for (const std::string& stage : StageNames()) {
      auto it = g.stage_ms_per_round.find(stage);
      absl::StrAppend(out, " ", Fixed(it == g.stage_ms_per_round.end() ? 0.0 : it->second, 1), " |");
    }
    absl::StrAppend(out, " ", Fixed(g.mean_wall_time_s, 2), " | ", Fixed(g.mean_motion_time_s, 2), " |\n");
  }
  absl::StrAppend(out, "\n");
}

void AppendFailures(const Summary& summary, std::string* out) {
  absl::StrAppend(
      out,
      "## Failures, retries and fallbacks\n\n| Configuration | family | episodes | below 0.99 | no "
      "TaskFinished | at bound | retries / ep. | fallback rounds / ep. | most frequent reasons |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---|\n");
  for (const ConfigSummary& c : summary.configs) {
    for (const GroupStats& g : c.families) {
      std::vector<std::string> reasons;
      for (size_t i = 0; i < std::min<size_t>(3, g.failure_reasons.size()); ++i) {
        reasons.push_back(absl::StrCat(g.failure_reasons[i].first, " (", g.failure_reasons[i].second, ")"));
      }
      absl::StrAppend(out, "| ", c.config.name, " | ", g.family, " | ", g.episodes, " | ",
                      g.episodes - g.successes, " | ", g.errors, " | ",
                      absl::StrFormat("%.0f%%", 100.0 * g.at_bound_fraction), " | ", Fixed(g.mean_retries, 2),
                      " | ", Fixed(g.mean_fallback_rounds, 2), " | ",
                      Cell(reasons.empty() ? "-" : absl::StrJoin(reasons, "; ")), " |\n");
    }
  }
  absl::StrAppend(out,
                  "\nReasons are grouped with service addresses, numbers and subtask ids replaced by # "
                  "(episodes.jsonl has them in full). Every sequential round is single-arm by design, so its "
                  "fallback count equals its rounds.\n");
}

}  // namespace

std::string FamilyLabel(const std::string& family) {
  if (family == "stack-blocks-in-zone") return "(a) stack-blocks-in-zone";
  if (family == "blocks-in-bowls") return "(b) blocks-in-bowls";
  if (family == "symmetric-letters") return "(c) symmetric-letters";
  if (family == "assemble-kit") return "(d) assemble-kit";
  return family;
}

std::string RenderMarkdownReport(const Summary& summary, const std::vector<TargetResult>& targets,
                                 const RunInfo& run) {
  std::string out = "# ExS2D benchmark\n\n";
  absl::StrAppend(
      &out, "Generated by `exs2d_bench` from the episode records of this run.\n\n", "- Command: `",
      run.command, "`\n", "- Split: ", run.split, "; families: ", absl::StrJoin(run.families, ", "), "\n",
      "- Episodes per family: ", run.episodes_per_family(), " (seeds ", SeedsText(run.seeds),
      ", the same for every configuration)\n", "- Configurations: ", absl::StrJoin(run.configs, ", "), "\n",
      "- Episodes run: ", run.episodes_run, " of ", run.episodes_planned,
      run.stopped_early ? " (stopped early)" : "", "; concurrency ", run.concurrency, "; wall ",
      absl::StrFormat("%.1f", run.wall_time_s / 60), " min",
      run.host.empty() ? "" : absl::StrCat(" on ", run.host),
      run.started_at.empty() ? "" : absl::StrCat("; started ", run.started_at), "\n",
      run.reaggregated
          ? "- Aggregated again from this run's episodes.jsonl (`exs2d_bench --from`); the episodes "
            "were not re-run\n"
          : "",
      "\n");
  absl::StrAppend(
      &out,
      "SR = percentage of episodes whose reward reaches 0.99 (Ravens' done threshold); mean reward is "
      "reported beside it. Steps = rounds executed (a round: each arm performs at most one "
      "pick-and-place). Averages are macro-averages: the mean of the per-family figures.\n\n");
  AppendTableOne(summary, &out);
  AppendRewardTable(summary, &out);
  AppendSuccessSteps(summary, &out);
  AppendTableTwo(summary, run, &out);
  AppendTargets(targets, run, &out);
  AppendOverhead(summary, &out);
  AppendFailures(summary, &out);
  return out;
}

}  // namespace exs2d::bench
