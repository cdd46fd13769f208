#include "tools/bench/summary_json.h"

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
              {"success_rate_pct", g.success_rate_pct},
              {"mean_reward", g.mean_reward},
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

}  // namespace

json SummaryToJson(const Summary& summary, const std::vector<TargetResult>& targets, const RunInfo& run) {
  json configs = json::array();
  for (const ConfigSummary& c : summary.configs) {
    json families = json::array();
    for (const GroupStats& g : c.families) families.push_back(GroupToJson(g));
    configs.push_back({{"name", c.config.name},
                       {"label", c.config.label},
                       {"role", c.config.role == ConfigRole::kMainMode ? "main" : "ablation"},
                       {"mode", ExecutionModeName(c.config.mode)},
                       {"allocation_mode", AllocationModeName(c.config.allocation)},
                       {"mask_mode", MaskModeName(c.config.mask)},
                       {"infer_precedence", c.config.infer_precedence},
                       {"families", families},
                       {"pooled", GroupToJson(c.pooled)},
                       {"macro",
                        {{"families", c.macro.families},
                         {"complete", c.macro.complete},
                         {"success_rate_pct", c.macro.success_rate_pct},
                         {"mean_reward", c.macro.mean_reward},
                         {"mean_rounds", c.macro.mean_rounds},
                         {"mean_rounds_lower_bound", c.macro.mean_lower_bound},
                         {"mean_cost_m", c.macro.mean_cost_m},
                         {"success_families", c.macro.success_families},
                         {"success_mean_rounds", c.macro.success_mean_rounds},
                         {"success_mean_rounds_lower_bound", c.macro.success_mean_lower_bound},
                         {"mean_rounds_physical_bound", c.macro.mean_physical_bound},
                         {"success_mean_rounds_physical_bound", c.macro.success_mean_physical_bound}}}});
  }
  json target_list = json::array();
  for (const TargetResult& t : targets) {
    target_list.push_back({{"id", t.id},
                           {"target", t.target},
                           {"measured", t.measured},
                           {"verdict", VerdictName(t.verdict)},
                           {"why", t.why}});
  }
  return json{
      {"run",
       {{"command", run.command},
        {"split", run.split},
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
       {{"success", "reward_available and reward >= 0.99"},
        {"steps", "rounds executed"},
        {"macro_average", "mean of the per-family figures"},
        {"overhead_per_round", "(capture + describe + generate + ground + plan) / rounds, per episode"},
        {"wall_overhead_per_round", "(wall_time - execute - evaluate) / rounds, per episode"}}},
      {"target_conditions_note", TargetConditionsNote(run)},
      {"configs", configs},
      {"targets", target_list}};
}

}  // namespace exs2d::bench
