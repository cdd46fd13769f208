// Why the motion of one action could not be planned, as a value instead of a message: which subtask, which
// arm, in which phase of its pick-and-place, and against what (the other arm, its own links, a scene object,
// the table or a static obstacle, the safety envelope; or no IK / no continuous straight segment; or no
// free-space path in time). The round planner attaches it to the status of every failed kinematics solve
// (RoundPlanner's IK of hovers and straight descents) and every failed motion (MotionBuilder), and decides
// from it alone, never from the message, whether a handoff may fix a failure and at which end (a failure
// against the other arm at the pick side rules that arm out of the pick, at the place side out of the
// place), which subtask a round's failure belongs to (reported per subtask in RoundPlan::unplannable), and
// the phase of a simultaneity group's typed failure (group_motion_failure.h).
//
// The message stays for humans ("move to place hover: goal configuration in collision: left/link3 -
// right/link2"); the payload (WithMotionFailure / MotionFailureFromStatus) carries the same facts typed.
//
// Phases (an arm's pick-and-place in order; the names are DualArmTrajectory::phases'): kPickHover "hover"
// (free move to the hover above the pick), kPickDescent "descend", kGrasp "grasp", kPickAscent "lift",
// kSecondPick "second_pick" (a pair that picks one after the other), kPlaceHover "transport" (free move to
// the hover above the place, object held), kPlaceDescent "descend_to_place", kRelease "release",
// kPlaceAscent "retreat", kPark "park".
//
// Thread-safety: plain values and pure functions.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_MOTION_FAILURE_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_MOTION_FAILURE_H_

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace exs2d::coordinator {

enum class ActionPhase {
  kUnknown,
  kPickHover,
  kPickDescent,
  kGrasp,
  kPickAscent,
  kSecondPick,
  kPlaceHover,
  kPlaceDescent,
  kRelease,
  kPlaceAscent,
  kPark,
};

// What the failing arm runs into, or why it cannot move there at all.
enum class Obstruction {
  kUnknown,
  kOtherArm,        // A link or the held object of another arm ("right/link2", "right/held:block_red").
  kOwnArm,          // Its own links or held object (self collision).
  kSceneObject,     // A scene box or an object placed earlier in the round (by name).
  kEnvironment,     // The table or one of the cell's static obstacles.
  kSafetyEnvelope,  // The tool tip would leave the cell's safety envelope.
  kUnreachable,     // No IK solution, or no continuous straight segment (a joint limit, the edge of reach).
  kNoPath,          // The free-space planner found no path in time (no collision at start or goal).
};

struct MotionFailure {
  std::string subtask_id;  // The action's subtask; empty when the failure concerns no single action.
  std::string arm;         // The failing arm ("left"); empty when unknown.
  ActionPhase phase = ActionPhase::kUnknown;
  Obstruction against = Obstruction::kUnknown;
  std::string body;      // The failing arm's colliding body ("left/link3"); empty without a collision.
  std::string obstacle;  // The other body ("right/link2", "block_red_0", "table", "safety_envelope").

  // The pick end of the action (hover, descent, grasp, ascent) or its place end (hover, descent, release,
  // ascent): the end a handoff would take off this arm.
  bool at_pick() const;
  bool at_place() const;

  bool operator==(const MotionFailure& other) const;
};

// "hover", "descend", ... (the names above); "unknown".
absl::string_view PhaseName(ActionPhase phase);
// "other_arm", "own_arm", "scene_object", "environment", "safety_envelope", "unreachable", "no_path",
// "unknown".
absl::string_view ObstructionName(Obstruction against);

// "left at place hover (transport) against other arm right/link2" — how reasons name a typed failure.
std::string DescribeMotionFailure(const MotionFailure& failure);

// The failure for a collision between `body_a` and `body_b` (checker body names: "<arm>/<link>",
// "<arm>/held:<object>", "<arm>/tool_tip", "table", a box name, "safety_envelope"): the failing arm is the
// one of `acting_arms` whose body is involved (else any arm whose body is), the other body is what it runs
// into, classified against `arm_names` (every arm of the cell) and `scene_names` (scene and placed boxes).
MotionFailure FailureFromContact(const std::string& body_a, const std::string& body_b,
                                 const std::vector<std::string>& arm_names,
                                 const std::set<std::string>& acting_arms,
                                 const std::set<std::string>& scene_names);

// `status` (not OK) with `failure` attached as a payload; the code and message are kept.
absl::Status WithMotionFailure(absl::Status status, const MotionFailure& failure);

// The failure attached by WithMotionFailure; nullopt for any other status.
std::optional<MotionFailure> MotionFailureFromStatus(const absl::Status& status);

inline constexpr char kMotionFailureUrl[] = "type.exs2d.dev/exs2d.coordinator.MotionFailure";

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_MOTION_FAILURE_H_
