// Atomic pick-and-place subtasks and their precedence DAG (docs/architecture.md §1), shared by the subtask generator
// (which produces them), the coordinator (which schedules them), the simulated task families (ground truth)
// and the orchestrator. No protobuf types here.
#ifndef EXS2D_COMMON_DOMAIN_SUBTASK_H_
#define EXS2D_COMMON_DOMAIN_SUBTASK_H_

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/domain/scene.h"

namespace exs2d::domain {

// What a subtask names: enough for grounding to find the object again in a new observation (category, colour,
// label) and, where known, the id of the object in the scene description the plan was made from.
struct ObjectRef {
  std::string object_id;  // Id in the scene description; may be empty.
  ObjectCategory category = ObjectCategory::kUnknown;
  std::string color;
  std::string label;
  std::string description;  // Human words, e.g. "red block", "left E hole".
};

struct Subtask {
  std::string id;    // Unique within a plan, e.g. "s1".
  std::string text;  // "put the red block in the red bowl".
  ObjectRef pick;    // The object to pick.
  ObjectRef target;  // Where it goes: a zone, bowl, kit hole, or the block to stack on.
  std::vector<std::string> predecessors;  // Ids of subtasks that must be done first.
  // Subtasks with the same non-empty group must start in the same round, one per arm; empty = none.
  std::string simultaneity_group;
};

// Checks that ids are non-empty and unique, every predecessor names a subtask of the plan, the precedence
// graph has no cycle, and every simultaneity group is well formed: exactly two members (one per arm: a group
// of one, or of more than two, is rejected), neither member an ancestor of the other (directly or
// transitively), and the groups taken as one round each leave the plan acyclic (group {a, b} and group
// {c, d} with c after a and b after d can never run). INVALID_ARGUMENT listing every offender otherwise,
// naming the field (`subtasks[i].simultaneity_group`) and the ids.
absl::Status ValidateSubtaskDag(const std::vector<Subtask>& subtasks);

// Kahn levels L_1..L_K (docs/architecture.md §6): level k holds the subtasks all of whose predecessors lie in
// earlier levels and, for a simultaneity group member, whose partner's predecessors do too: both members of a
// group are always in the same level (the level of the later one). Within a level, subtasks keep their input
// order. Same errors as ValidateSubtaskDag.
absl::StatusOr<std::vector<std::vector<std::string>>> ComputeLevels(const std::vector<Subtask>& subtasks);

// Members of each simultaneity group (group name -> ids in input order); subtasks without a group are left
// out. No validation.
std::vector<std::pair<std::string, std::vector<std::string>>> SimultaneityGroups(
    const std::vector<Subtask>& subtasks);

// The number of members a simultaneity group has: one per arm of the dual-arm cell.
inline constexpr int kSimultaneityGroupSize = 2;

// The plan without the subtasks in `removed` and every subtask that depends on one of them, directly or
// through others, or shares a simultaneity group with one (a group runs whole or not at all): what can
// still be done once those are given up. Input order is kept; ids in `removed`
// that name no subtask are ignored. Expects a valid DAG (ValidateSubtaskDag).
std::vector<Subtask> WithoutSubtasksAndDependents(const std::vector<Subtask>& subtasks,
                                                  const std::set<std::string>& removed);

}  // namespace exs2d::domain

#endif  // EXS2D_COMMON_DOMAIN_SUBTASK_H_
