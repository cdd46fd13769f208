#include "tools/bench/summary_json.h"

#include "tools/bench/paper_tables.h"

namespace exs2d::bench {
namespace {

using nlohmann::json;

json GroupToJson(const GroupStats& g) {
  json reasons = json::array();
  for (const auto& [reason, count] : g.failure_reasons)
    reasons.push_back({{"reason", reason}, {"count", count}});
  return json{{"family", g.family},
              {"episodes", g.episodes},
              {"finished", g.finished},
              {"errors", g.errors},
              {"successes", g.successes},
              {"sr", g.sr_paper},
              {"strict_success_pct", g.success_rate_pct},
              {"success_rate_pct", g.success_rate_pct},
              {"mean_reward", g.mean_reward},
              {"steps", g.mean_paper_steps},
              {"episodes_with_single_arm_plan", g.single_arm_planned},
              {"mean_rounds", g.mean_rounds},
              {"mean_rounds_lower_bound", g.mean_lower_bound},
              {"rounds_over_bound", g.rounds_over_bound},
              {"at_bound_fraction", g.at_bound_fraction},
              {"mean_cost_m", g.mean_cost_m},
              {"success_episodes_with_bound", g.success_bounded},
              {"success_mean_rounds", g.success_mean_rounds},
              {"success_mean_rounds_lower_bound", g.success_mean_lower_bound},
              {"success_rounds_over_bound", g.success_rounds_over_bound},
              {"mean_rounds_physical_bound", g.mean_physical_bound},
              {"at_physical_bound_fraction", g.at_physical_bound_fraction},
              {"success_mean_rounds_physical_bound", g.success_mean_physical_bound},
              {"success_rounds_over_physical_bound", g.success_rounds_over_physical_bound},
              {"mean_rounds_reach_bound", g.mean_reach_bound},
              {"success_mean_rounds_reach_bound", g.success_mean_reach_bound},
              {"success_rounds_over_reach_bound", g.success_rounds_over_reach_bound},
              {"mean_retries", g.mean_retries},
              {"mean_fallback_rounds", g.mean_fallback_rounds},
              {"mean_wall_time_s", g.mean_wall_time_s},
              {"mean_motion_time_s", g.mean_motion_time_s},
              {"overhead_samples", g.overhead_samples},
              {"overhead_per_round_p50_ms", g.overhead_p50_ms},
              {"overhead_per_round_p90_ms", g.overhead_p90_ms},
              {"wall_overhead_per_round_p50_ms", g.wall_overhead_p50_ms},
              {"stage_ms_per_round", g.stage_ms_per_round},
              {"failure_reasons", reasons}};
}

json PaperToJson() {
  json table_one = json::array();
  for (const PaperTableOneRow& row : kPaperTableOne) {
    json families = json::object();
    for (size_t i = 0; i < kPaperFamilies.size(); ++i) {
      families[kPaperFamilies[i]] = {{"sr", row.sr[i]}, {"steps", row.steps[i]}};
    }
    table_one.push_back(
        {{"method", row.method}, {"families", families}, {"macro", {{"sr", row.macro_sr}, {"steps", row.macro_steps}}}});
  }
  json table_two = json::array();
  for (const PaperTableTwoRow& row : kPaperTableTwo) {
    json r = {{"config", row.config}, {"variant", row.variant}, {"sr", row.sr}};
    r["cost"] = row.cost < 0 ? json(nullptr) : json(row.cost);
    table_two.push_back(r);
  }
  return {{"source", "arXiv 2606.19897, Tables I and II"}, {"table_one", table_one}, {"table_two", table_two}};
}

json ConfigToJson(const ConfigSummary& c) {
    json families = json::array();
    for (const GroupStats& g : c.families) families.push_back(GroupToJson(g));
    return {{"name", c.config.name},
            {"label", c.config.label},
            {"role", c.config.role == ConfigRole::kMainMode ? "main" : "ablation"},
            {"mode", ExecutionModeName(c.config.mode)},
            {"allocation_mode", std::string(coordinator::AllocationModeName(c.config.allocation))},
            {"mask_mode", std::string(grounding::MaskModeName(c.config.mask))},
            {"infer_precedence", c.config.infer_precedence},
            {"families", families},
            {"pooled", GroupToJson(c.pooled)},
            {"macro",
             {{"families", c.macro.families},
              {"complete", c.macro.complete},
              {"sr", c.macro.sr_paper},
              {"strict_success_pct", c.macro.success_rate_pct},
              {"success_rate_pct", c.macro.success_rate_pct},
              {"mean_reward", c.macro.mean_reward},
              {"steps", c.macro.mean_paper_steps},
              {"mean_rounds", c.macro.mean_rounds},
              {"mean_rounds_lower_bound", c.macro.mean_lower_bound},
              {"mean_cost_m", c.macro.mean_cost_m},
              {"success_families", c.macro.success_families},
              {"success_mean_rounds", c.macro.success_mean_rounds},
              {"success_mean_rounds_lower_bound", c.macro.success_mean_lower_bound},
              {"mean_rounds_physical_bound", c.macro.mean_physical_bound},
              {"success_mean_rounds_physical_bound", c.macro.success_mean_physical_bound},
              {"mean_rounds_reach_bound", c.macro.mean_reach_bound},
              {"success_mean_rounds_reach_bound", c.macro.success_mean_reach_bound}}}};
}

}  // namespace

json SummaryToJson(const Summary& summary, const std::vector<TargetResult>& targets, const RunInfo& run,
                   const std::optional<OracleRow>& oracle) {
  json configs = json::array();
  for (const ConfigSummary& c : summary.configs) configs.push_back(ConfigToJson(c));
  json target_list = json::array();
  for (const TargetResult& t : targets) {
    target_list.push_back({{"id", t.id},
                           {"target", t.target},
                           {"measured", t.measured},
                           {"verdict", VerdictName(t.verdict)},
                           {"why", t.why}});
  }
  json oracle_json = nullptr;
  if (oracle.has_value()) {
    oracle_json = ConfigToJson(oracle->summary);
    oracle_json["source"] = oracle->source;
    oracle_json["grounder"] = oracle->grounder;
  }
  json out{{"run",
            {{"command", run.command},
             {"split", run.split},
             {"grounder", run.grounder},
             {"grounder_config", run.grounder_config},
             {"families", run.families},
             {"seeds", run.seeds},
             {"episodes_per_family", run.episodes_per_family()},
             {"configs", run.configs},
             {"ablation_base", run.ablation_base},
             {"concurrency", run.concurrency},
             {"episodes_planned", run.episodes_planned},
             {"episodes_run", run.episodes_run},
             {"stopped_early", run.stopped_early},
             {"wall_time_s", run.wall_time_s},
             {"reaggregated", run.reaggregated},
             {"started_at", run.started_at},
             {"host", run.host}}},
           {"definitions",
            {{"sr",
              "the paper's SR (section V-A): 100 x mean partial-credit reward over every episode (0 "
              "for an episode without a reward)"},
             {"strict_success_pct", "percent of episodes with reward_available and reward >= 0.99"},
             {"success", "reward_available and reward >= 0.99"},
             {"steps",
              "the paper's Steps: rounds executed for a successful episode; for a failed one the "
              "single-arm plan's step count (single_arm_steps: one pick-and-place per ground-truth "
              "subtask, two for a subtask no single arm does end to end), at least its rounds"},
             {"mean_rounds", "rounds executed (ours), finished episodes"},
             {"rounds_reach_bound",
              "reach-aware rounds bound with reach decided by closed-form IK "
              "(common/robot/analytic_ik.h), not the planner's IK filter"},
             {"macro_average", "mean of the per-family figures"},
             {"overhead_per_round", "(capture + describe + generate + ground + plan) / rounds, per episode"},
             {"wall_overhead_per_round", "(wall_time - execute - evaluate) / rounds, per episode"}}},
           {"target_conditions_note", TargetConditionsNote(run)},
           {"comparison_note", kPaperComparisonNote},
           {"configs", configs},
           {"oracle", oracle_json},
           {"paper", PaperToJson()},
           {"targets", target_list}};
  // Only a merged run (exs2d_bench --merge) has this key, so a single run's summary.json is unchanged.
  if (!run.merged_from.empty()) {
    json shards = json::array();
    for (const MergedShard& shard : run.merged_from) {
      shards.push_back({{"source", shard.source},
                        {"command", shard.command},
                        {"seeds", shard.seeds},
                        {"episodes_run", shard.episodes_run},
                        {"stopped_early", shard.stopped_early},
                        {"wall_time_s", shard.wall_time_s},
                        {"started_at", shard.started_at},
                        {"host", shard.host}});
    }
    out["run"]["merged_from"] = shards;
  }
  return out;
}

}  // namespace exs2d::bench
