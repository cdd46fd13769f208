// The physical rounds bound of a benchmark episode: the fewest rounds in which the cell's arms could do the
// episode's ground-truth subtasks, given where each pick and place is and which arm reaches it
// (coordinator::ComputeReachAwareBound on the sim's scripted-demonstrator actions, arms parked).
//
// The orchestrator's rounds_lower_bound comes from the generated DAG alone (docs/architecture.md §6: count and precedence,
// as if both arms reached everything). On this cell the arms stand side by side, so a zone at the far end of
// the table is reachable by one arm only, and every block stacked in it is that arm's; a pick on one side
// with its place on the other takes a handoff (two actions). This bound counts both, from the same episode
// the sim world was reset to (family, seed, split), and it is still a lower bound for any schedule (see
// reach_bound.h); the report shows both bounds.
//
// Beside it, EpisodeBound::reach_rounds is the same count with reach decided by closed-form IK
// (reach_bound_analytic.h), independent of the planner's IK filter.
//
// Thread-safety: PhysicalBound is immutable after Create; Compute may run concurrently.
// Status codes: Create: the cell file's (NOT_FOUND, INVALID_ARGUMENT). Compute: NOT_FOUND for an unknown
// family, INVALID_ARGUMENT for a bad split or a generator failure, INTERNAL when the demonstrator names an
// object the episode lacks.
#ifndef EXS2D_TOOLS_BENCH_PHYSICAL_BOUND_H_
#define EXS2D_TOOLS_BENCH_PHYSICAL_BOUND_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/cell/cell_model.h"
#include "tools/bench/reach_bound_analytic.h"

namespace exs2d::bench {

struct EpisodeBound {
  int rounds = 0;  // The physical rounds lower bound (with pipelining).
  // The same bound with each arm's reach decided by closed-form IK (reach_bound_analytic.h) instead of the
  // round planner's IK filter; 0 when not computed.
  int reach_rounds = 0;
  int subtasks = 0;
  std::vector<std::string> relays;       // Subtasks that need a handoff.
  std::vector<std::string> unreachable;  // Subtasks no arm reaches (counted as reachable by both).
  // Subtasks only one arm does end to end, per cell arm.
  std::vector<int> only_by_arm;
};

class PhysicalBound final {
 public:
  // `cell_file`: the sim cell's YAML (deploy/cells/sim_default.yaml).
  static absl::StatusOr<std::unique_ptr<PhysicalBound>> Create(const std::string& cell_file);

  absl::StatusOr<EpisodeBound> Compute(absl::string_view family, uint64_t seed,
                                       absl::string_view split) const;

 private:
  PhysicalBound(std::shared_ptr<const cell::CellModel> cell, std::unique_ptr<AnalyticReachBound> analytic)
      : cell_(std::move(cell)), analytic_(std::move(analytic)) {}
  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<AnalyticReachBound> analytic_;
};

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_PHYSICAL_BOUND_H_
