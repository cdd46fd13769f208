#include "common/domain/subtask.h"

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::domain {
namespace {

// Kahn levels as indices. partner[i] >= 0: i may only join a level together with partner[i] (a simultaneity
// group counts as one node). Returns false, with the unassigned indices in *stuck, when no level can be
// formed (a cycle).
bool KahnLevels(const std::vector<Subtask>& subtasks, const std::map<std::string, int>& index_of,
                const std::vector<int>& partner, std::vector<std::vector<int>>* levels,
                std::vector<int>* stuck) {
  const int n = static_cast<int>(subtasks.size());
  std::vector<int> level_of(n, -1);
  int assigned = 0;
  while (assigned < n) {
    std::vector<bool> ready(n, false);
    for (int i = 0; i < n; ++i) {
      if (level_of[i] >= 0) continue;
      bool all_before = true;
      for (const std::string& predecessor : subtasks[i].predecessors) {
        const int p = index_of.at(predecessor);
        if (level_of[p] < 0 || level_of[p] >= static_cast<int>(levels->size())) {
          all_before = false;
          break;
        }
      }
      ready[i] = all_before;
    }
    std::vector<int> this_level;
    for (int i = 0; i < n; ++i) {
      if (ready[i] && (partner[i] < 0 || ready[partner[i]])) this_level.push_back(i);
    }
    if (this_level.empty()) {
      for (int i = 0; i < n; ++i) {
        if (level_of[i] < 0) stuck->push_back(i);
      }
      return false;
    }
    for (int i : this_level) level_of[i] = static_cast<int>(levels->size());
    levels->push_back(std::move(this_level));
    assigned += static_cast<int>(levels->back().size());
  }
  return true;
}

std::string Ids(const std::vector<Subtask>& subtasks, const std::vector<int>& indices) {
  std::vector<std::string> ids;
  for (int i : indices) ids.push_back(subtasks[i].id);
  return absl::StrJoin(ids, ", ");
}

}  // namespace

std::vector<std::pair<std::string, std::vector<std::string>>> SimultaneityGroups(
    const std::vector<Subtask>& subtasks) {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  std::map<std::string, size_t> slot;
  for (const Subtask& subtask : subtasks) {
    if (subtask.simultaneity_group.empty()) continue;
    auto [it, inserted] = slot.emplace(subtask.simultaneity_group, groups.size());
    if (inserted) groups.push_back({subtask.simultaneity_group, {}});
    groups[it->second].second.push_back(subtask.id);
  }
  return groups;
}

absl::Status ValidateSubtaskDag(const std::vector<Subtask>& subtasks) {
  return ComputeLevels(subtasks).status();
}

absl::StatusOr<std::vector<std::vector<std::string>>> ComputeLevels(const std::vector<Subtask>& subtasks) {
  const int n = static_cast<int>(subtasks.size());
  std::map<std::string, int> index_of;
  std::vector<std::string> problems;
  for (int i = 0; i < n; ++i) {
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
  // Simultaneity groups: exactly one member per arm.
  std::map<std::string, std::vector<int>> members;
  for (int i = 0; i < n; ++i) {
    if (!subtasks[i].simultaneity_group.empty()) members[subtasks[i].simultaneity_group].push_back(i);
  }
  std::vector<int> partner(n, -1);
  for (const auto& [group, indices] : members) {
    const int size = static_cast<int>(indices.size());
    if (size == kSimultaneityGroupSize) {
      partner[indices[0]] = indices[1];
      partner[indices[1]] = indices[0];
      continue;
    }
    problems.push_back(absl::StrCat(
        "subtasks[", indices[0], "].simultaneity_group: group \"", group, "\" has ", size,
        size == 1 ? " member (" : " members (", Ids(subtasks, indices), "); ",
        size == 1 ? absl::StrCat("a group needs exactly ", kSimultaneityGroupSize, " subtasks, one per arm")
                  : absl::StrCat("more than the ", kSimultaneityGroupSize, " arms, one member per arm")));
  }
  if (!problems.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("invalid subtask DAG: ", absl::StrJoin(problems, "; ")));
  }

  // The precedence graph alone must be acyclic.
  std::vector<std::vector<int>> plain_levels;
  std::vector<int> stuck;
  if (!KahnLevels(subtasks, index_of, std::vector<int>(n, -1), &plain_levels, &stuck)) {
    return absl::InvalidArgumentError(
        absl::StrCat("invalid subtask DAG: precedence cycle among subtasks ", Ids(subtasks, stuck)));
  }
  // No member may depend on its partner, directly or through other subtasks.
  std::vector<std::set<int>> ancestors(n);
  for (const std::vector<int>& level : plain_levels) {
    for (int i : level) {
      for (const std::string& predecessor : subtasks[i].predecessors) {
        const int p = index_of.at(predecessor);
        ancestors[i].insert(p);
        ancestors[i].insert(ancestors[p].begin(), ancestors[p].end());
      }
    }
  }
  for (const auto& [group, indices] : members) {
    for (int k = 0; k < 2; ++k) {
      const int member = indices[k];
      const int other = indices[1 - k];
      if (ancestors[member].count(other) == 0) continue;
      bool direct = false;
      for (const std::string& predecessor : subtasks[member].predecessors)
        direct |= predecessor == subtasks[other].id;
      problems.push_back(absl::StrCat("subtasks[", member, "].simultaneity_group: \"", subtasks[member].id,
                                      "\" depends ", direct ? "directly" : "transitively", " on \"",
                                      subtasks[other].id, "\" of the same simultaneity group \"", group,
                                      "\"; members must start in the same round"));
    }
  }
  if (!problems.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("invalid subtask DAG: ", absl::StrJoin(problems, "; ")));
  }
  // Each group as one round: groups must not wait on each other in a circle.
  std::vector<std::vector<int>> levels;
  stuck.clear();
  if (!KahnLevels(subtasks, index_of, partner, &levels, &stuck)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "invalid subtask DAG: simultaneity groups can never be scheduled: with each group's members starting "
        "in one round, the precedence has a cycle among subtasks ",
        Ids(subtasks, stuck)));
  }
  std::vector<std::vector<std::string>> ids;
  for (const std::vector<int>& level : levels) {
    ids.emplace_back();
    for (int i : level) ids.back().push_back(subtasks[i].id);
  }
  return ids;
}

std::vector<Subtask> WithoutSubtasksAndDependents(const std::vector<Subtask>& subtasks,
                                                  const std::set<std::string>& removed) {
  // Grow the removed set until no remaining subtask has a removed predecessor or a removed simultaneity
  // partner (a group runs whole or not at all).
  std::set<std::string> gone = removed;
  std::map<std::string, std::vector<std::string>> members;  // Group -> ids.
  for (const Subtask& subtask : subtasks) {
    if (!subtask.simultaneity_group.empty()) members[subtask.simultaneity_group].push_back(subtask.id);
  }
  for (bool grew = true; grew;) {
    grew = false;
    for (const Subtask& subtask : subtasks) {
      if (gone.count(subtask.id) != 0) continue;
      bool goes = std::any_of(subtask.predecessors.begin(), subtask.predecessors.end(),
                              [&](const std::string& predecessor) { return gone.count(predecessor) != 0; });
      if (!goes && !subtask.simultaneity_group.empty()) {
        const std::vector<std::string>& group = members[subtask.simultaneity_group];
        goes = std::any_of(group.begin(), group.end(),
                           [&](const std::string& id) { return gone.count(id) != 0; });
      }
      if (goes) {
        gone.insert(subtask.id);
        grew = true;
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
