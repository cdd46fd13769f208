// Why the round of a simultaneity group (two subtasks that must run together, one per arm; see
// scheduling/schedule.h) cannot run: the typed reason PlanRound attaches to its FAILED_PRECONDITION status
// instead of falling back to single actions or a relay. A caller reads it back with
// GroupMotionFailureFromStatus; the status message carries the same facts in words:
//   simultaneity group "fold" (g1@left + g2@right) cannot run together: phase grasp, arm left against
//   right/link6 (...)
//
// Phases, in the order a group round runs them on the shared clock (each starts and ends together for both
// arms): "hover" (free move to the pick hovers), "descend" (straight down to the grasps), "grasp", "lift"
// (straight up), "transport" (free move to the place hovers, objects held), "descend_to_place", "release",
// "retreat" (straight up), "park"; and "allocation" when the group cannot be given two arms at all (one arm
// is available, or the allocation mode is sequential), before any motion.
//
// Thread-safety: plain values and pure functions.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_GROUP_MOTION_FAILURE_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_GROUP_MOTION_FAILURE_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace exs2d::coordinator {

struct GroupMotionFailure {
  std::string group;                    // The simultaneity group's name.
  std::vector<std::string> assignment;  // "subtask@arm" per member, arm order ("g1@left", "g2@right").
  std::string phase;                    // One of the phases above.
  std::string arm;                      // The arm that collides or cannot reach ("left+right": both).
  // What it runs into: a body of the other arm ("right/link6"), the table, a scene object's id, a held
  // object ("right/held:corner_1"); "unreachable" (no IK / straight segment), or "no path" (the free-space
  // planner found none in time).
  std::string against;
  std::string detail;  // The underlying message, for humans.
  // Holds for the rest of the task whatever the observation (allocation mode sequential, one arm left):
  // retrying cannot help (PlanRoundFailure.lasting).
  bool lasting = false;
};

// FAILED_PRECONDITION with the message above and `failure` as a payload.
absl::Status GroupMotionError(const GroupMotionFailure& failure);

// `status` (message and code unchanged) with `failure` attached as GroupMotionError attaches it.
absl::Status WithGroupMotionFailure(absl::Status status, const GroupMotionFailure& failure);

// The failure attached by GroupMotionError; nullopt for any other status.
std::optional<GroupMotionFailure> GroupMotionFailureFromStatus(const absl::Status& status);

// Payload type URL of the attached failure.
inline constexpr char kGroupMotionFailureUrl[] = "type.exs2d.dev/exs2d.coordinator.GroupMotionFailure";

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_GROUP_MOTION_FAILURE_H_
