// Checks applied to every plan before it leaves the service, whoever made it: model output is untrusted input
// (docs/architecture.md §9), and the rules backend is held to the same contract. Pure functions, thread-safe.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_PLAN_VALIDATOR_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_PLAN_VALIDATOR_H_

#include <vector>

#include "absl/status/status.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"

namespace exs2d::subtask {

// The scene must have at least one object, every object a non-empty id, and ids must be unique.
// INVALID_ARGUMENT naming the offending field (`scene.objects[3].id`) otherwise.
absl::Status ValidateScene(const domain::SceneDescription& scene);

// The plan must be non-empty; subtask ids unique and non-empty, every predecessor an id of the plan, no
// precedence cycle (domain::ValidateSubtaskDag); every subtask must have text; pick.object_id and
// target.object_id must name objects of `scene`; pick and target differ; the picked object is movable (not a
// zone, kit or kit hole); no object is picked twice. INVALID_ARGUMENT listing every problem otherwise.
absl::Status ValidatePlan(const std::vector<domain::Subtask>& subtasks, const domain::SceneDescription& scene);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_PLAN_VALIDATOR_H_
