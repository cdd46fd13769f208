#include "services/coordinator/scheduling/grounding_candidates.h"

#include <algorithm>
#include <set>

#include "absl/strings/str_cat.h"

namespace exs2d::coordinator {
namespace {

absl::StatusOr<std::set<std::string>> IdSet(const std::vector<std::string>& ids,
                                            const std::set<std::string>& known, const char* field) {
  std::set<std::string> out;
  for (const std::string& id : ids) {
    if (known.count(id) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": names unknown subtask \"", id, "\""));
    }
    out.insert(id);
  }
  return out;
}

}  // namespace

absl::StatusOr<GroundingCandidates> FindGroundingCandidates(const std::vector<domain::Subtask>& subtasks,
                                                            const std::vector<std::string>& done,
                                                            const std::vector<std::string>& failed) {
  if (absl::Status status = domain::ValidateSubtaskDag(subtasks); !status.ok()) return status;
  std::set<std::string> ids;
  for (const domain::Subtask& subtask : subtasks) ids.insert(subtask.id);
  absl::StatusOr<std::set<std::string>> done_set = IdSet(done, ids, "done_subtask_ids");
  if (!done_set.ok()) return done_set.status();
  absl::StatusOr<std::set<std::string>> failed_set = IdSet(failed, ids, "failed_subtask_ids");
  if (!failed_set.ok()) return failed_set.status();
  auto open = [&](const std::string& id) { return done_set->count(id) == 0 && failed_set->count(id) == 0; };

  GroundingCandidates out;
  std::set<std::string> ready;
  for (const domain::Subtask& subtask : subtasks) {
    if (!open(subtask.id)) continue;
    bool all_done = true;
    for (const std::string& predecessor : subtask.predecessors)
      all_done = all_done && done_set->count(predecessor) > 0;
    if (all_done) {
      out.ready.push_back(subtask.id);
      ready.insert(subtask.id);
    }
  }
  // A simultaneity group member is ready only together with its partner (and not at all once one failed).
  for (const auto& [group, members] : domain::SimultaneityGroups(subtasks)) {
    const bool together = std::all_of(members.begin(), members.end(),
                                      [&](const std::string& id) { return ready.count(id) > 0; });
    if (together) continue;
    for (const std::string& id : members) ready.erase(id);
  }
  out.ready.erase(std::remove_if(out.ready.begin(), out.ready.end(),
                                 [&](const std::string& id) { return ready.count(id) == 0; }),
                  out.ready.end());
  for (const domain::Subtask& subtask : subtasks) {
    if (!open(subtask.id)) continue;
    int unmet_ready = 0;
    bool other_unmet = false;
    for (const std::string& predecessor : subtask.predecessors) {
      if (done_set->count(predecessor) > 0) continue;
      if (ready.count(predecessor) > 0) {
        ++unmet_ready;
      } else {
        other_unmet = true;
      }
    }
    if (ready.count(subtask.id) > 0 || (unmet_ready == 1 && !other_unmet))
      out.candidates.push_back(subtask.id);
  }
  return out;
}

}  // namespace exs2d::coordinator
