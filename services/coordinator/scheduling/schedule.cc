#include "services/coordinator/scheduling/schedule.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace exs2d::coordinator {

absl::string_view AllocationModeName(AllocationMode mode) {
  switch (mode) {
    case AllocationMode::kPaperGreedy:
      return "paper_greedy";
    case AllocationMode::kOptimal:
      return "optimal";
    case AllocationMode::kFixed:
      return "fixed";
    case AllocationMode::kNoPrecedence:
      return "no_precedence";
    case AllocationMode::kSequential:
      return "sequential";
  }
  return "unknown";
}

absl::StatusOr<AllocationMode> ParseAllocationMode(absl::string_view name) {
  for (AllocationMode mode : {AllocationMode::kPaperGreedy, AllocationMode::kOptimal, AllocationMode::kFixed,
                              AllocationMode::kNoPrecedence, AllocationMode::kSequential}) {
    if (AllocationModeName(mode) == name) return mode;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("allocation mode: unknown \"", name,
                   "\" (expected paper_greedy, optimal, fixed, no_precedence or sequential)"));
}

bool ScheduledRound::pipelined() const {
  return std::any_of(actions.begin(), actions.end(),
                     [](const ScheduledAction& action) { return !action.place_after_subtask_id.empty(); });
}

bool ScheduledRound::simultaneous() const {
  return actions.size() == 2 && !actions[0].simultaneity_group.empty() &&
         actions[0].simultaneity_group == actions[1].simultaneity_group;
}

int RoundsLowerBound::no_pipelining() const {
  return std::max({count, precedence_no_pipelining, reachability});
}

int RoundsLowerBound::with_pipelining() const {
  return std::max({count, precedence_pipelined, reachability});
}

}  // namespace exs2d::coordinator
