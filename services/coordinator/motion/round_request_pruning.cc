#include "services/coordinator/motion/round_request_pruning.h"

#include <algorithm>

#include "common/domain/subtask.h"

namespace exs2d::coordinator {

RoundRequest WithoutSubtasksAndDependents(const RoundRequest& request, const std::set<std::string>& removed) {
  RoundRequest rest = request;
  rest.subtasks = domain::WithoutSubtasksAndDependents(request.subtasks, removed);
  std::set<std::string> kept;
  for (const domain::Subtask& subtask : rest.subtasks) kept.insert(subtask.id);
  auto gone = [&](const std::string& id) { return kept.count(id) == 0; };
  rest.done.erase(std::remove_if(rest.done.begin(), rest.done.end(), gone), rest.done.end());
  rest.actions.erase(std::remove_if(rest.actions.begin(), rest.actions.end(),
                                    [&](const PickPlaceAction& action) { return gone(action.subtask_id); }),
                     rest.actions.end());
  return rest;
}

}  // namespace exs2d::coordinator
