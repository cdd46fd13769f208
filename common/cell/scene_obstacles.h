// The one rule for which scene objects a planner must not hit: every object DescribeScene reports, at its
// pose, except flat markings on the table. The coordinator plans PlanRound against exactly these boxes, and
// its family-scene tests build theirs with the same function, so tests and production plan against the same
// obstacles.
//
// What is flat: zones (painted areas) and kit holes (outlines on the kit's top face; the kit itself is an
// obstacle and the piece is released just above it), and any object with no extent along some axis (a size
// <= 0.1 mm: a described object with no height, or with a footprint the describer could not measure).
//
// Frames and units: world frame (table surface z = 0, z up), meters, radians. A box spans z from
// top_height_m - size_z_m to top_height_m over the object's footprint (size_x_m along its own x at yaw).
//
// Thread-safety: pure functions. Status codes: none (the objects were validated where they were read).
#ifndef EXS2D_COMMON_CELL_SCENE_OBSTACLES_H_
#define EXS2D_COMMON_CELL_SCENE_OBSTACLES_H_

#include <string>
#include <vector>

#include "common/domain/scene.h"
#include "common/robot/collision_types.h"

namespace exs2d::cell {

// True for zones, kit holes and objects without extent along some axis: nothing an arm or a carried object
// can hit.
bool IsFlatMarking(const domain::SceneObject& object);

// Every scene object that is not a flat marking, as a collision box named by the object's id, in scene
// order, skipping objects whose id is in `exclude_ids`.
std::vector<robot::BoxObstacle> ObstaclesFromScene(const domain::SceneDescription& scene,
                                                   const std::vector<std::string>& exclude_ids = {});

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_SCENE_OBSTACLES_H_
