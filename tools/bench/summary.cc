#include "tools/bench/summary.h"

#include <algorithm>
#include <cmath>

namespace exs2d::bench {

const ConfigSummary* Summary::Find(const std::string& config) const {
  for (const ConfigSummary& c : configs) {
    if (c.config.name == config) return &c;
  }
  return nullptr;
}

const GroupStats* Summary::Find(const std::string& config, const std::string& family) const {
  const ConfigSummary* c = Find(config);
  if (c == nullptr) return nullptr;
  for (const GroupStats& g : c->families) {
    if (g.family == family) return &g;
  }
  return nullptr;
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  q = std::clamp(q, 0.0, 1.0);
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t low = static_cast<size_t>(std::floor(position));
  const size_t high = std::min(low + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(low);
  return values[low] + (values[high] - values[low]) * fraction;
}

double OverheadPerRoundMs(const EpisodeRecord& record) {
  if (record.rounds == 0) return 0.0;
  double seconds = 0.0;
  for (const std::string& stage : OverheadStageNames()) seconds += record.StageSeconds(stage);
  return 1000.0 * seconds / record.rounds;
}

double WallOverheadPerRoundMs(const EpisodeRecord& record) {
  if (record.rounds == 0) return 0.0;
  const double seconds =
      std::max(0.0, record.wall_time_s - record.StageSeconds("execute") - record.StageSeconds("evaluate"));
  return 1000.0 * seconds / record.rounds;
}

GroupStats ComputeGroupStats(const std::vector<const EpisodeRecord*>& records) {
  GroupStats g;
  if (records.empty()) return g;
  g.config = records.front()->config;
  g.family = records.front()->family;
  std::vector<double> overhead, wall_overhead;
  std::map<std::string, int> reasons;
  double reward_sum = 0.0, rounds_sum = 0.0, cost_sum = 0.0, retries_sum = 0.0, fallback_sum = 0.0;
  double wall_sum = 0.0, motion_sum = 0.0, bounded_rounds_sum = 0.0, bound_sum = 0.0;
  int bounded = 0, at_bound = 0, at_physical = 0, success_physical = 0, success_reach = 0;
  double physical_sum = 0.0, reach_sum = 0.0, paper_steps_sum = 0.0;
  for (const EpisodeRecord* r : records) {
    if (r->family != g.family) g.family.clear();
    ++g.episodes;
    if (r->Success()) {
      ++g.successes;
    } else {
      ++reasons[ReasonCategory(r->FailureReason())];
    }
    reward_sum += r->PartialReward();
    paper_steps_sum += r->PaperSteps();
    if (r->single_arm_steps > 0) ++g.single_arm_planned;
    if (!r->finished) continue;
    ++g.finished;
    rounds_sum += r->rounds;
    cost_sum += r->cost_m;
    retries_sum += r->retries;
    fallback_sum += r->fallback_rounds;
    wall_sum += r->wall_time_s;
    motion_sum += r->motion_time_s;
    if (r->rounds_physical_bound > 0) {
      ++g.physical_bounded;
      physical_sum += r->rounds_physical_bound;
      if (r->rounds <= r->rounds_physical_bound) ++at_physical;
    }
    if (r->rounds_reach_bound > 0) {
      ++g.reach_bounded;
      reach_sum += r->rounds_reach_bound;
    }
    if (r->rounds_lower_bound > 0) {
      ++bounded;
      bounded_rounds_sum += r->rounds;
      bound_sum += r->rounds_lower_bound;
      if (r->rounds <= r->rounds_lower_bound) ++at_bound;
      if (r->Success()) {
        ++g.success_bounded;
        g.success_mean_rounds += r->rounds;
        g.success_mean_lower_bound += r->rounds_lower_bound;
        if (r->rounds_physical_bound > 0) {
          ++success_physical;
          g.success_mean_physical_bound += r->rounds_physical_bound;
        }
        if (r->rounds_reach_bound > 0) {
          ++success_reach;
          g.success_mean_reach_bound += r->rounds_reach_bound;
        }
      }
    }
    if (r->rounds > 0) {
      overhead.push_back(OverheadPerRoundMs(*r));
      wall_overhead.push_back(WallOverheadPerRoundMs(*r));
      for (const std::string& stage : StageNames()) {
        g.stage_ms_per_round[stage] += 1000.0 * r->StageSeconds(stage) / r->rounds;
      }
    }
  }
  g.errors = g.episodes - g.finished;
  g.success_rate_pct = 100.0 * g.successes / g.episodes;
  g.mean_reward = reward_sum / g.episodes;
  g.sr_paper = 100.0 * g.mean_reward;
  g.mean_paper_steps = paper_steps_sum / g.episodes;
  if (g.finished > 0) {
    g.mean_rounds = rounds_sum / g.finished;
    g.mean_cost_m = cost_sum / g.finished;
    g.mean_retries = retries_sum / g.finished;
    g.mean_fallback_rounds = fallback_sum / g.finished;
    g.mean_wall_time_s = wall_sum / g.finished;
    g.mean_motion_time_s = motion_sum / g.finished;
  }
  if (bounded > 0) {
    g.mean_lower_bound = bound_sum / bounded;
    g.rounds_over_bound = bounded_rounds_sum / bound_sum;
    g.at_bound_fraction = static_cast<double>(at_bound) / bounded;
  }
  if (g.physical_bounded > 0) {
    g.mean_physical_bound = physical_sum / g.physical_bounded;
    g.at_physical_bound_fraction = static_cast<double>(at_physical) / g.physical_bounded;
  }
  g.success_physical = g.success_bounded > 0 && success_physical == g.success_bounded;
  if (g.success_physical) {
    g.success_rounds_over_physical_bound = g.success_mean_rounds / g.success_mean_physical_bound;
    g.success_mean_physical_bound /= g.success_bounded;
  } else {
    g.success_mean_physical_bound = 0.0;
  }
  if (g.reach_bounded > 0) g.mean_reach_bound = reach_sum / g.reach_bounded;
  g.success_reach = g.success_bounded > 0 && success_reach == g.success_bounded;
  if (g.success_reach) {
    g.success_rounds_over_reach_bound = g.success_mean_rounds / g.success_mean_reach_bound;
    g.success_mean_reach_bound /= g.success_bounded;
  } else {
    g.success_mean_reach_bound = 0.0;
  }
  if (g.success_bounded > 0) {
    g.success_rounds_over_bound = g.success_mean_rounds / g.success_mean_lower_bound;
    g.success_mean_rounds /= g.success_bounded;
    g.success_mean_lower_bound /= g.success_bounded;
  }
  g.overhead_samples = static_cast<int>(overhead.size());
  g.overhead_p50_ms = Percentile(overhead, 0.5);
  g.overhead_p90_ms = Percentile(overhead, 0.9);
  g.wall_overhead_p50_ms = Percentile(wall_overhead, 0.5);
  if (!overhead.empty()) {
    for (auto& [stage, ms] : g.stage_ms_per_round) ms /= static_cast<double>(overhead.size());
  }
  g.failure_reasons.assign(reasons.begin(), reasons.end());
  std::stable_sort(g.failure_reasons.begin(), g.failure_reasons.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return g;
}

Summary Summarize(const std::vector<EpisodeRecord>& records, const std::vector<BenchConfig>& configs,
                  const std::vector<std::string>& families) {
  Summary summary;
  summary.families = families;
  for (const BenchConfig& config : configs) {
    ConfigSummary c;
    c.config = config;
    std::vector<const EpisodeRecord*> all;
    int rounds_families = 0, bound_families = 0, physical_families = 0, reach_families = 0;
    c.macro.success_physical = true;
    c.macro.success_reach = true;
    for (const std::string& family : families) {
      std::vector<const EpisodeRecord*> group;
      for (const EpisodeRecord& r : records) {
        if (r.config == config.name && r.family == family) group.push_back(&r);
      }
      if (group.empty()) continue;
      all.insert(all.end(), group.begin(), group.end());
      GroupStats g = ComputeGroupStats(group);
      ++c.macro.families;
      c.macro.success_rate_pct += g.success_rate_pct;
      c.macro.mean_reward += g.mean_reward;
      c.macro.sr_paper += g.sr_paper;
      c.macro.mean_paper_steps += g.mean_paper_steps;
      if (g.finished > 0) {
        ++rounds_families;
        c.macro.mean_rounds += g.mean_rounds;
        c.macro.mean_cost_m += g.mean_cost_m;
      }
      if (g.success_bounded > 0) {
        ++c.macro.success_families;
        c.macro.success_mean_rounds += g.success_mean_rounds;
        c.macro.success_mean_lower_bound += g.success_mean_lower_bound;
        c.macro.success_physical = c.macro.success_physical && g.success_physical;
        c.macro.success_mean_physical_bound += g.success_mean_physical_bound;
        c.macro.success_reach = c.macro.success_reach && g.success_reach;
        c.macro.success_mean_reach_bound += g.success_mean_reach_bound;
      }
      if (g.finished > 0 && g.reach_bounded == g.finished) {
        ++reach_families;
        c.macro.mean_reach_bound += g.mean_reach_bound;
      }
      if (g.finished > 0 && g.physical_bounded == g.finished) {
        ++physical_families;
        c.macro.mean_physical_bound += g.mean_physical_bound;
      }
      if (g.mean_lower_bound > 0) {
        ++bound_families;
        c.macro.mean_lower_bound += g.mean_lower_bound;
      }
      c.families.push_back(std::move(g));
    }
    if (all.empty()) continue;
    c.macro.complete = c.macro.families == static_cast<int>(families.size());
    c.macro.success_rate_pct /= c.macro.families;
    c.macro.mean_reward /= c.macro.families;
    c.macro.sr_paper /= c.macro.families;
    c.macro.mean_paper_steps /= c.macro.families;
    if (rounds_families > 0) {
      c.macro.mean_rounds /= rounds_families;
      c.macro.mean_cost_m /= rounds_families;
    }
    if (bound_families > 0) c.macro.mean_lower_bound /= bound_families;
    if (physical_families > 0) c.macro.mean_physical_bound /= physical_families;
    c.macro.success_physical = c.macro.success_physical && c.macro.success_families > 0;
    c.macro.success_reach = c.macro.success_reach && c.macro.success_families > 0;
    if (reach_families > 0) c.macro.mean_reach_bound /= reach_families;
    if (c.macro.success_families > 0) {
      c.macro.success_mean_rounds /= c.macro.success_families;
      c.macro.success_mean_lower_bound /= c.macro.success_families;
      c.macro.success_mean_physical_bound =
          c.macro.success_physical ? c.macro.success_mean_physical_bound / c.macro.success_families : 0.0;
      c.macro.success_mean_reach_bound =
          c.macro.success_reach ? c.macro.success_mean_reach_bound / c.macro.success_families : 0.0;
    }
    c.pooled = ComputeGroupStats(all);
    c.pooled.family.clear();
    summary.configs.push_back(std::move(c));
  }
  return summary;
}

}  // namespace exs2d::bench
