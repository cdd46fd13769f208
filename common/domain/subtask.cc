#include "common/domain/subtask.h"

#include <map>
#include <set>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::domain {

absl::Status ValidateSubtaskDag(const std::vector<Subtask>& subtasks) {
  return ComputeLevels(subtasks).status();
}

absl::StatusOr<std::vector<std::vector<std::string>>> ComputeLevels(const std::vector<Subtask>& subtasks) {
  std::map<std::string, int> index_of;
  std::vector<std::string> problems;
  for (int i = 0; i < static_cast<int>(subtasks.size()); ++i) {
    const std::string& id = subtasks[i].id;
    if (id.empty()) {
      problems.push_back(absl::StrCat("subtasks[", i, "].id is empty"));
    } else if (!index_of.emplace(id, i).second) {
      problems.push_back(absl::StrCat("duplicate subtask id \"", id, "\""));
    }
  }
  for (const Subtask& subtask : subtasks) {
    for (const std::string& predecessor : subtask.predecessors) {
      if (index_of.find(predecessor) == index_of.end()) {
        problems.push_back(
            absl::StrCat("subtask \"", subtask.id, "\" names unknown predecessor \"", predecessor, "\""));
      } else if (predecessor == subtask.id) {
        problems.push_back(absl::StrCat("subtask \"", subtask.id, "\" is its own predecessor"));
      }
    }
  }
  if (!problems.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("invalid subtask DAG: ", absl::StrJoin(problems, "; ")));
  }

  const int n = static_cast<int>(subtasks.size());
  std::vector<int> level_of(n, -1);
  std::vector<std::vector<std::string>> levels;
  int assigned = 0;
  while (assigned < n) {
    std::vector<int> this_level;
    for (int i = 0; i < n; ++i) {
      if (level_of[i] >= 0) continue;
      bool ready = true;
      for (const std::string& predecessor : subtasks[i].predecessors) {
        const int p = index_of.at(predecessor);
        if (level_of[p] < 0 || level_of[p] >= static_cast<int>(levels.size())) {
          ready = false;
          break;
        }
      }
      if (ready) this_level.push_back(i);
    }
    if (this_level.empty()) {
      std::vector<std::string> cyclic;
      for (int i = 0; i < n; ++i) {
        if (level_of[i] < 0) cyclic.push_back(subtasks[i].id);
      }
      return absl::InvalidArgumentError(
          absl::StrCat("invalid subtask DAG: precedence cycle among subtasks ", absl::StrJoin(cyclic, ", ")));
    }
    std::vector<std::string> ids;
    for (int i : this_level) {
      level_of[i] = static_cast<int>(levels.size());
      ids.push_back(subtasks[i].id);
    }
    levels.push_back(std::move(ids));
    assigned += static_cast<int>(this_level.size());
  }
  return levels;
}

std::vector<Subtask> WithoutSubtasksAndDependents(const std::vector<Subtask>& subtasks,
                                                  const std::set<std::string>& removed) {
  // Grow the removed set until no remaining subtask has a removed predecessor (at most one pass per DAG
  // level).
  std::set<std::string> gone = removed;
  for (bool grew = true; grew;) {
    grew = false;
    for (const Subtask& subtask : subtasks) {
      if (gone.count(subtask.id) != 0) continue;
      for (const std::string& predecessor : subtask.predecessors) {
        if (gone.count(predecessor) != 0) {
          gone.insert(subtask.id);
          grew = true;
          break;
        }
      }
    }
  }
  std::vector<Subtask> kept;
  for (const Subtask& subtask : subtasks) {
    if (gone.count(subtask.id) == 0) kept.push_back(subtask);
  }
  return kept;
}

}  // namespace exs2d::domain
