// Ground-truth environment description e_t of an episode (common/domain SceneDescription): every object with
// its category, colour, label and pose, and a sentence listing them. The subtask generator's benchmark feeds
// it to the generator in place of grounding's DescribeScene, so its score does not depend on perception.
//
// Frames: world; SceneObject::pose is the footprint centre (the geometry's bounding-box centre, which may
// differ from the object frame origin by a millimetre for letters). Thread-safety: pure function.
#ifndef EXS2D_SIM_TASKS_SCENE_TEXT_H_
#define EXS2D_SIM_TASKS_SCENE_TEXT_H_

#include "common/domain/scene.h"
#include "sim/tasks/episode.h"

namespace exs2d::sim::tasks {

// Describes the objects at `poses` (object id -> pose; objects missing from it are at their initial pose).
domain::SceneDescription DescribeScene(const Episode& episode, const ObjectPoseMap& poses);
// Describes the initial scene.
domain::SceneDescription DescribeScene(const Episode& episode);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_SCENE_TEXT_H_
