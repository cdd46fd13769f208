// Scripted-demonstrator poses for the ground-truth subtasks: for each subtask, where a suction tool picks
// the object and where it releases it so that the object ends at its PlaceTarget. Used by the oracle replay
// test of the sim backend and as ground truth by the grounding benchmarks.
//
// Convention (suction, object rigidly attached while held): the tool's yaw equals the object's yaw at pick,
// and the object turns by place_yaw - pick_yaw. pick_position is the grasp point on the object's top face
// (TaskObject::grasp_point_m at height_m, or the PlaceTarget's own grasp point where it has one: each end of
// a tray carried by two arms; the top centre for blocks); place_position is where that same
// point is when the object's frame is at object_place_pose / object_place_z_m (object bottom height).
// Yaw: the target yaw modulo the object's symmetry that is nearest its current yaw; the current yaw when the
// target ignores yaw (bowls, zones).
//
// Frames: world, meters, radians. Thread-safety: pure functions.
#ifndef EXS2D_SIM_TASKS_ORACLE_H_
#define EXS2D_SIM_TASKS_ORACLE_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "sim/tasks/episode.h"

namespace exs2d::sim::tasks {

struct OracleAction {
  std::string subtask_id;
  std::string object_id;
  std::string target_object_id;
  Eigen::Vector3d pick_position_m = Eigen::Vector3d::Zero();
  double pick_yaw_rad = 0.0;
  Eigen::Vector3d place_position_m = Eigen::Vector3d::Zero();
  double place_yaw_rad = 0.0;
  domain::Se2Pose object_place_pose;  // Where the object's frame ends.
  double object_place_z_m = 0.0;      // Height of the object's bottom at release.
};

// Open-loop ground truth: every subtask of the episode in its listed order (a topological order), each pick
// from the object's initial pose and each place assuming the earlier subtasks ended exactly on target.
// INVALID_ARGUMENT when the episode's targets do not match its subtasks or name unknown objects.
absl::StatusOr<std::vector<OracleAction>> OracleActions(const Episode& episode);

// Closed-loop: the action for one subtask given the objects' current poses (missing objects keep their
// initial pose). A block stacked on another goes on top of where that block actually is.
// INVALID_ARGUMENT for an unknown subtask id or an episode whose targets name unknown objects.
absl::StatusOr<OracleAction> OracleActionFor(const Episode& episode, absl::string_view subtask_id,
                                             const ObjectPoseMap& current_poses);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_ORACLE_H_
