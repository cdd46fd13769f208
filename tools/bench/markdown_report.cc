#include "tools/bench/markdown_report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "tools/bench/paper_tables.h"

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

// Table I header: "| Method | (a) ... SR | Steps | ... | Avg SR | Avg Steps |" and its rule line.
void AppendFamilyHeader(const Summary& summary, const char* first, const char* second, std::string* out) {
  absl::StrAppend(out, "| Method |");
  for (const std::string& family : summary.families)
    absl::StrAppend(out, " ", FamilyLabel(family), " ", first, " | ", second, " |");
  absl::StrAppend(out, " Avg ", first, " | Avg ", second, " |\n|---|");
  for (size_t i = 0; i < summary.families.size(); ++i) absl::StrAppend(out, "---:|---:|");
  absl::StrAppend(out, "---:|---:|\n");
}

// The dual configuration whose episodes give the bound rows (dual_optimal preferred).
const ConfigSummary* BoundSource(const Summary& summary) {
  const ConfigSummary* bound_source = nullptr;
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role != ConfigRole::kMainMode) continue;
    if (c.config.mode == ExecutionMode::kDual && (bound_source == nullptr || c.config.name == kDualOptimal)) {
      bound_source = &c;
    }
  }
  return bound_source;
}

void AppendTableOne(const Summary& summary, const RunInfo& run, std::string* out) {
  absl::StrAppend(out,
                  "## Table I: SR and Steps per family, the paper's definitions\n\n"
                  "SR = mean partial-credit reward x 100 over every episode (the paper's §V-A); Steps = "
                  "rounds executed for a successful episode and, for a failed one, the steps of its "
                  "single-arm plan (one pick-and-place per ground-truth subtask, two for a subtask no "
                  "single arm does end to end; never fewer than the rounds it ran). Grounder: ",
                  run.grounder.empty() ? "not recorded" : absl::StrCat("`", run.grounder, "`"), ".\n\n");
  AppendFamilyHeader(summary, "SR", "Steps", out);
  for (const PaperTableOneRow& paper : kPaperTableOne) {
    absl::StrAppend(out, "| ", paper.method, " |");
    for (const std::string& family : summary.families) {
      const int i = PaperFamilyIndex(family);
      if (i < 0) {
        absl::StrAppend(out, " - | - |");
      } else {
        absl::StrAppend(out, " ", Fixed(paper.sr[i], 2), " | ", Fixed(paper.steps[i], 2), " |");
      }
    }
    absl::StrAppend(out, " ", Fixed(paper.macro_sr, 2), " | ", Fixed(paper.macro_steps, 2), " |\n");
  }
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role != ConfigRole::kMainMode) continue;
    absl::StrAppend(out, "| ", c.config.label, " |");
    for (const std::string& family : summary.families) {
      const GroupStats* g = summary.Find(c.config.name, family);
      if (g == nullptr) {
        absl::StrAppend(out, " - | - |");
      } else {
        absl::StrAppend(out, " ", Fixed(g->sr_paper, 2), " | ", Fixed(g->mean_paper_steps, 2), " |");
      }
    }
    absl::StrAppend(out, " ", Fixed(c.macro.sr_paper, 2), " | ", Fixed(c.macro.mean_paper_steps, 2), " |\n");
  }
  absl::StrAppend(out, "\n", kPaperComparisonNote,
                  " The paper's CLIPort macro Steps (6.27) is what its table prints; its per-family Steps "
                  "average to 7.32.\n\n");

  absl::StrAppend(out,
                  "### Table I, our definitions: strict success (%) and rounds executed\n\n"
                  "Strict success = percent of episodes whose reward reaches 0.99 (Ravens' done "
                  "threshold); Steps = rounds executed, over finished episodes, failed ones included.\n\n");
  AppendFamilyHeader(summary, "strict %", "rounds", out);
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role != ConfigRole::kMainMode) continue;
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
  const ConfigSummary* bound_source = BoundSource(summary);
  if (bound_source != nullptr) {
    auto bound_row = [&](const char* name, double GroupStats::*field, double macro) {
      absl::StrAppend(out, "| ", name, " |");
      for (const std::string& family : summary.families) {
        const GroupStats* g = summary.Find(bound_source->config.name, family);
        absl::StrAppend(out, " | ", g != nullptr && g->*field > 0 ? Fixed(g->*field, 2) : "-", " |");
      }
      absl::StrAppend(out, " | ", macro > 0 ? Fixed(macro, 2) : "-", " |\n");
    };
    bound_row("rounds lower bound, DAG only (two arms that reach everything)", &GroupStats::mean_lower_bound,
              bound_source->macro.mean_lower_bound);
    if (bound_source->macro.mean_physical_bound > 0) {
      bound_row("rounds lower bound, physical (the planner's IK filter decides reach)",
                &GroupStats::mean_physical_bound, bound_source->macro.mean_physical_bound);
    }
    if (bound_source->macro.mean_reach_bound > 0) {
      bound_row("rounds lower bound, reach by closed-form IK (independent of the planner)",
                &GroupStats::mean_reach_bound, bound_source->macro.mean_reach_bound);
    }
  }
  absl::StrAppend(out, "\n");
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
      "bound / closed-form-IK reach bound, episodes). The DAG-only bound is the orchestrator's (count and precedence of the generated "
      "subtasks, as if both arms reached everything); the physical bound adds which arm reaches each "
      "ground-truth pick and place from its park configuration (a subtask only one arm reaches is that "
      "arm's; a pick and a place on opposite sides take two actions), computed by the bench from the "
      "episode's seed (tools/bench/physical_bound.h) with the round planner's IK filter; the reach bound "
      "is the same count with reach decided by closed-form IK over every yaw step and approach height "
      "(tools/bench/reach_bound_analytic.h), so an IK false negative of the planner cannot raise it.\n\n"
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
            absl::StrFormat(" %.2f / %.2f / %s / %s (%d) |", g->success_mean_rounds, g->success_mean_lower_bound,
                            g->success_physical ? Fixed(g->success_mean_physical_bound, 2) : std::string("-"),
                            g->success_reach ? Fixed(g->success_mean_reach_bound, 2) : std::string("-"),
                            g->success_bounded));
      }
    }
    if (c.macro.success_families == 0) {
      absl::StrAppend(out, " - |\n");
    } else {
      absl::StrAppend(
          out,
          absl::StrFormat(
              " %.2f / %.2f / %s / %s |\n", c.macro.success_mean_rounds, c.macro.success_mean_lower_bound,
              c.macro.success_physical ? Fixed(c.macro.success_mean_physical_bound, 2) : std::string("-"),
              c.macro.success_reach ? Fixed(c.macro.success_mean_reach_bound, 2) : std::string("-")));
    }
  }
  absl::StrAppend(out, "\n");
}

void AppendTableTwo(const Summary& summary, const RunInfo& run, const std::optional<OracleRow>& oracle,
                    std::string* out) {
  absl::StrAppend(out, "## Table II: ablations, SR and Cost (m), macro-average\n\n");
  std::vector<const ConfigSummary*> ablations;
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role == ConfigRole::kAblation) ablations.push_back(&c);
  }
  if (ablations.empty() && !oracle.has_value()) {
    absl::StrAppend(out,
                    "No ablation was run (`--ablations=table2` runs the four of the paper's Table II; "
                    "`--oracle_from=DIR` adds the oracle row from a run with `--grounder=oracle`).\n\n");
    return;
  }
  // The full system the ablations start from (--ablation_base).
  const std::string base_name = run.ablation_base.empty() ? std::string(kDualOptimal) : run.ablation_base;
  const ConfigSummary* full = summary.Find(base_name);
  const PaperTableTwoRow* paper_full = PaperTableTwoFor("full");
  absl::StrAppend(out,
                  "SR is the paper's (mean partial-credit reward x 100); strict = percent of episodes at "
                  "reward >= 0.99. Grounder: ",
                  run.grounder.empty() ? "not recorded" : absl::StrCat("`", run.grounder, "`"), ".\n\n",
                  "| Variant | allocation | mask | infer_precedence | SR | strict % | Steps | Cost (m) | "
                  "SR vs full | Cost vs full | paper SR | paper Cost | paper SR vs full |\n"
                  "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto row = [&](const ConfigSummary& c, const std::string& label, const std::string& paper_key,
                 bool is_full) {
    absl::StrAppend(out, "| ", Cell(label), " | ", coordinator::AllocationModeName(c.config.allocation),
                    " | ", grounding::MaskModeName(c.config.mask), " | ",
                    c.config.infer_precedence ? "true" : "false", " | ", Fixed(c.macro.sr_paper, 2), " | ",
                    Fixed(c.macro.success_rate_pct, 2), " | ", Fixed(c.macro.mean_paper_steps, 2), " | ",
                    Fixed(c.macro.mean_cost_m, 2), " | ");
    if (is_full || full == nullptr) {
      absl::StrAppend(out, "- | - |");
    } else {
      absl::StrAppend(out, absl::StrCat(Signed(c.macro.sr_paper - full->macro.sr_paper), " | ",
                                        Signed(c.macro.mean_cost_m - full->macro.mean_cost_m), " |"));
    }
    const PaperTableTwoRow* paper = PaperTableTwoFor(paper_key);
    if (paper == nullptr) {
      absl::StrAppend(out, " - | - | - |\n");
    } else {
      absl::StrAppend(out, " ", Fixed(paper->sr, 2), " | ", paper->cost < 0 ? "-" : Fixed(paper->cost, 2),
                      " | ", is_full ? "-" : Signed(paper->sr - paper_full->sr), " |\n");
    }
  };
  if (full != nullptr) row(*full, absl::StrCat("full: ", full->config.label), "full", true);
  for (const ConfigSummary* c : ablations) row(*c, c->config.label, c->config.name, false);
  if (oracle.has_value()) {
    row(oracle->summary,
        absl::StrCat("with oracle (perfect upstream predictions): ", oracle->summary.config.label, ", grounder ",
                     oracle->grounder.empty() ? "not recorded" : oracle->grounder),
        "oracle", false);
  }
  if (full == nullptr) {
    absl::StrAppend(out, "\nThe full system (", base_name, ") was not run, so no difference is shown.\n");
  }
  absl::StrAppend(
      out,
      "\nNo mask = mask_mode NONE (the Q-maps see the whole observation); fixed mask = FIXED (a fixed "
      "square around the detection, no refinement); no precedence reasoning = allocation "
      "NO_PRECEDENCE (pairs are formed without the DAG levels); fixed allocation = FIXED (each "
      "subtask to the arm on its side). The mask modes reach the grounding backend (GroundSubtask "
      "mask_mode); whether they change anything depends on the backend (the classical grounder locates "
      "objects by colour and shape, so they change little there). `infer_precedence` (a separate row "
      "when run) switches the subtask generator's precedence reasoner on instead of the plan's own "
      "precedence.");
  if (oracle.has_value()) {
    absl::StrAppend(out, " The oracle row is the ", oracle->summary.config.name, " episodes of ",
                    Cell(oracle->source),
                    " (ground-truth scene and the scripted demonstrator's pick and place from the sim "
                    "world, services/grounding/backends/oracle), on the seeds that run used.");
  }
  absl::StrAppend(out, " ", kPaperComparisonNote, "\n\n");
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

std::string GrounderLine(const RunInfo& run) {
  return absl::StrCat("- Grounder: ", run.grounder.empty() ? "not recorded" : absl::StrCat("`", run.grounder, "`"),
                      run.grounder_config.empty() ? "" : absl::StrCat(" (config `", run.grounder_config, "`)"),
                      "\n");
}

// A merged run (exs2d_bench --merge): one line per run it was made from.
std::string MergedFromLines(const RunInfo& run) {
  if (run.merged_from.empty()) return "";
  std::string out =
      absl::StrCat("- Merged from ", run.merged_from.size(),
                   " runs' episodes.jsonl (`exs2d_bench --merge`; the wall time above is the sum "
                   "of theirs; the episodes were not re-run):\n");
  for (const MergedShard& shard : run.merged_from) {
    absl::StrAppend(&out, "  - `", shard.source, "`: seeds ", SeedsText(shard.seeds), ", ",
                    shard.episodes_run, " episodes", shard.stopped_early ? " (stopped early)" : "", ", wall ",
                    absl::StrFormat("%.1f", shard.wall_time_s / 60), " min",
                    shard.host.empty() ? "" : absl::StrCat(" on ", shard.host),
                    shard.started_at.empty() ? "" : absl::StrCat(", started ", shard.started_at), "; `",
                    shard.command, "`\n");
  }
  return out;
}

}  // namespace

std::string FamilyLabel(const std::string& family) {
  if (family == "stack-blocks-in-zone") return "(a) stack-blocks-in-zone";
  if (family == "blocks-in-bowls") return "(b) blocks-in-bowls";
  if (family == "symmetric-letters") return "(c) symmetric-letters";
  if (family == "assemble-kit") return "(d) assemble-kit";
  if (family == "roll-in-bowl-then-lid") return "(g) roll-in-bowl-then-lid";
  if (family == "carry-tray-to-stand") return "(h') carry-tray-to-stand";
  if (family == "fold-cloth") return "(h) fold-cloth";
  return family;
}

std::string RenderMarkdownReport(const Summary& summary, const std::vector<TargetResult>& targets,
                                 const RunInfo& run, const std::optional<OracleRow>& oracle) {
  std::string out = "# ExS2D benchmark\n\n";
  absl::StrAppend(
      &out, "Generated by `exs2d_bench` from the episode records of this run.\n\n", "- Command: `",
      run.command, "`\n", GrounderLine(run), "- Split: ", run.split,
      "; families: ", absl::StrJoin(run.families, ", "), "\n",
      "- Episodes per family: ", run.episodes_per_family(), " (seeds ", SeedsText(run.seeds),
      ", the same for every configuration)\n", "- Configurations: ", absl::StrJoin(run.configs, ", "), "\n",
      "- Episodes run: ", run.episodes_run, " of ", run.episodes_planned,
      run.stopped_early ? " (stopped early)" : "", "; concurrency ", run.concurrency, "; wall ",
      absl::StrFormat("%.1f", run.wall_time_s / 60), " min",
      run.host.empty() ? "" : absl::StrCat(" on ", run.host),
      run.started_at.empty() ? "" : absl::StrCat("; started ", run.started_at), "\n",
      run.reaggregated && run.merged_from.empty()
          ? "- Aggregated again from this run's episodes.jsonl (`exs2d_bench --from`); the episodes "
            "were not re-run\n"
          : "",
      MergedFromLines(run), "\n");
  absl::StrAppend(
      &out,
      "SR is the paper's: the mean partial-credit reward x 100; the strict success share (reward >= "
      "0.99, Ravens' done threshold) stands beside it under its own name. Steps is the paper's: rounds "
      "executed (a round: each arm performs at most one pick-and-place), a failed episode counted with "
      "its single-arm plan; rounds executed stand beside it. Averages are macro-averages: the mean of "
      "the per-family figures.\n\n");
  AppendTableOne(summary, run, &out);
  AppendRewardTable(summary, &out);
  AppendSuccessSteps(summary, &out);
  AppendTableTwo(summary, run, oracle, &out);
  AppendTargets(targets, run, &out);
  AppendOverhead(summary, &out);
  AppendFailures(summary, &out);
  return out;
}

}  // namespace exs2d::bench
