// Atomic pick-and-place subtasks and their precedence DAG (DESIGN §1), shared by the subtask generator
// (which produces them), the coordinator (which schedules them), the simulated task families (ground truth)
// and the orchestrator. No protobuf types here.
#ifndef EXS2D_COMMON_DOMAIN_SUBTASK_H_
#define EXS2D_COMMON_DOMAIN_SUBTASK_H_

#include <string>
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

// Checks that ids are non-empty and unique, every predecessor names a subtask of the plan, and the
// precedence graph has no cycle. INVALID_ARGUMENT listing every offender otherwise.
absl::Status ValidateSubtaskDag(const std::vector<Subtask>& subtasks);

// Kahn levels L_1..L_K (DESIGN §6): level k holds the subtasks all of whose predecessors lie in earlier
// levels. Within a level, subtasks keep their input order. Same errors as ValidateSubtaskDag.
absl::StatusOr<std::vector<std::vector<std::string>>> ComputeLevels(const std::vector<Subtask>& subtasks);

}  // namespace exs2d::domain

#endif  // EXS2D_COMMON_DOMAIN_SUBTASK_H_
