// Which subtasks the next round may use, from the DAG and what is done or given up: the ready set (every
// predecessor done) and, for pipelining, the subtasks one step behind it (every predecessor done but exactly
// one, and that one ready), so a pair can stack the second object on the first within one round. The
// orchestrator grounds exactly these (ComputeLevelsResponse.grounding_candidate_ids), and after a round it
// starts grounding the candidates PlanRound predicts for the next one (next_grounding_candidate_ids).
//
// A failed subtask (retries used up) is neither ready nor a candidate, and a subtask behind it waits.
//
// Thread-safety: pure function. Status codes: INVALID_ARGUMENT for a malformed DAG (ValidateSubtaskDag) or a
// done or failed id that names no subtask (the field named).
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_GROUNDING_CANDIDATES_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_GROUNDING_CANDIDATES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/domain/subtask.h"

namespace exs2d::coordinator {

struct GroundingCandidates {
  std::vector<std::string> ready;       // Not done, not failed, every predecessor done. DAG order.
  std::vector<std::string> candidates;  // `ready` and the pipelining candidates, DAG order.
};

absl::StatusOr<GroundingCandidates> FindGroundingCandidates(const std::vector<domain::Subtask>& subtasks,
                                                            const std::vector<std::string>& done,
                                                            const std::vector<std::string>& failed = {});

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_GROUNDING_CANDIDATES_H_
