// The one rule for which scene objects a planner must not hit, and as what shape: every object DescribeScene
// reports, at its pose, except flat markings on the table. The coordinator plans PlanRound against exactly
// these boxes, the arm gateway's safety validator checks rounds against them, and the coordinator's
// family-scene tests build theirs with the same function, so tests and production plan against the same
// obstacles.
//
// What is flat: zones (painted areas) and kit holes (outlines on the kit's top face; the kit itself is an
// obstacle and the piece is released just above it), and any object with no extent along some axis (a size
// <= 0.1 mm: a described object with no height, or with a footprint the describer could not measure).
//
// What shape: an object is one solid box over its footprint, unless it is an open container whose hollow
// perception measured (domain::SceneObject::opening, a bowl): then it is its parts, a floor slab and walls
// along its outline, so that only the rim and the floor are obstacles and a finger over or into the hollow
// is free. Parts: the floor (absent when floor_height_m is 0): one box inside the walls, or, for a chamfered
// outline, two crossed boxes inside the inner octagon; the walls: 4 along the footprint's sides (full length
// for a rectangle), and for a chamfer of at least wall_thickness_m x tan(22.5 deg) 4 more along the cut
// corners, the side walls then running that much past the corner so no gap opens inside a joint. Every part
// lies within the object's box. An opening that does not fit the box (domain::ValidateOpening) is ignored:
// the object stays one solid box.
//
// Names: every box of an object is named by the object's id (several boxes may share one name), so the
// allowed-touch sets, SideTouchingBoxes, the carried-object rules and every "box.name == object id" test
// keep meaning the object. EnclosingBox gives the one box of an object (its bounding box: what a carrying
// arm holds).
//
// Frames and units: world frame (table surface z = 0, z up), meters, radians. A box spans z from
// top_height_m - size_z_m to top_height_m over the object's footprint (size_x_m along its own x at yaw).
//
// Riding objects: RidingOn names the objects lying on one that is carried (a block on a tray), which move
// with it; the coordinator and the gateway leave them out of the obstacles of a carry alike.
//
// Thread-safety: pure functions. Status codes: none (the objects were validated where they were read).
#ifndef EXS2D_COMMON_CELL_SCENE_OBSTACLES_H_
#define EXS2D_COMMON_CELL_SCENE_OBSTACLES_H_

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/domain/scene.h"
#include "common/robot/collision_types.h"

namespace exs2d::cell {

// True for zones, kit holes and objects without extent along some axis: nothing an arm or a carried object
// can hit.
bool IsFlatMarking(const domain::SceneObject& object);

// Every scene object that is not a flat marking, as its collision boxes (one solid box, or a measured
// container's floor and walls) named by the object's id, in scene order, skipping objects whose id is in
// `exclude_ids`.
std::vector<robot::BoxObstacle> ObstaclesFromScene(const domain::SceneDescription& scene,
                                                   const std::vector<std::string>& exclude_ids = {});

// The box enclosing every box of `boxes` named `name` (an object's parts), in the frame of the first one
// (for a container, its floor or a side wall: the object's yaw), named `name`; nullopt when none has that
// name. For a solid object, its box; for a container, its footprint box from bottom to rim.
std::optional<robot::BoxObstacle> EnclosingBox(const std::vector<robot::BoxObstacle>& boxes,
                                               const std::string& name);

// The names of the boxes that ride on the object `carrier_name` when it is lifted (a block on a tray): the
// boxes of other objects whose centre lies over the carrier's enclosing box footprint and whose bottom is
// above the carrier's bottom (by more than 1 mm) and not above its top. Whoever carries the carrier carries
// them too, by friction: they are no obstacles to it or to its holders from its grasp to its release. Empty
// when no box is named `carrier_name`.
std::set<std::string> RidingOn(const std::vector<robot::BoxObstacle>& boxes, const std::string& carrier_name);

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_SCENE_OBSTACLES_H_
