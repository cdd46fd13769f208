// exs2d.coordination.v1 / exs2d.common.v1 messages <-> the scheduler's and round planner's plain types. The only
// place in the coordinator where protobuf types meet planning types.
#ifndef EXS2D_SERVICES_COORDINATOR_COORDINATION_CONVERSIONS_H_
#define EXS2D_SERVICES_COORDINATOR_COORDINATION_CONVERSIONS_H_

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/robot/collision_types.h"
#include "exs2d/coordination/v1/coordination.pb.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

absl::StatusOr<AllocationMode> FromProto(exs2d::coordination::v1::AllocationMode mode);
absl::StatusOr<std::string> FromProto(exs2d::coordination::v1::Planner planner);

absl::StatusOr<std::vector<robot::BoxObstacle>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::Box>& boxes, const std::string& field);

// Actions as grounded, without object ids (RoundRequestFromProto adds them from ActionWithObjects). Fields
// are named `<field_name>[i]<suffix>.…`. INVALID_ARGUMENT naming the field for a missing subtask_id, a bad
// pose or an object size that is not finite or above 0.5 m.
absl::StatusOr<std::vector<PickPlaceAction>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::GroundedAction>& actions,
    absl::string_view field_name = "actions", absl::string_view suffix = "");

// What RoundPlanner::PlanRound plans with, from a PlanRound call, the way production and the family-scene
// tests both reach it: scene boxes are cell::ObstaclesFromScene(scene_objects) followed by `obstacles`;
// actions are `actions` (no ids) then `grounded_actions` with their pick_object_id / place_object_id as
// PickPlaceAction::pick_object_id / place_target_id, each id one of scene_objects or obstacles; pipelining
// candidates get their predicted place (PredictPipelinedPlaces) or are dropped. INVALID_ARGUMENT naming the
// field for an unknown id, two actions for one subtask, an unknown done or failed id, and what the other
// conversions refuse.
absl::StatusOr<RoundRequest> RoundRequestFromProto(const exs2d::coordination::v1::PlanRoundRequest& request);

absl::StatusOr<std::vector<ArmJointState>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::ArmState>& arms, const std::set<std::string>& excluded);

// `relay_action`: the executed relay leg when action.relay() (its place is the relay point), else null; a
// relay assignment has relay = true and relay_place_pose = the top-down tool pose at that release.
// `planned`: the action as planned (its place, predicted for a pipelined one, becomes place_pose); null
// leaves place_pose unset.
exs2d::coordination::v1::Assignment ToProto(const ScheduledAction& action,
                                            const PickPlaceAction* relay_action = nullptr,
                                            const PickPlaceAction* planned = nullptr);
exs2d::common::v1::DualArmTrajectory ToProto(const DualArmTrajectory& trajectory, const ScheduledRound& round);

// The subtasks a failed PlanRound names (coordination.proto PlanRoundFailure): a simultaneity group's members
// (GroupMotionFailure payload) or the subtask of a typed motion failure (MotionFailure payload), each with
// the status message as the reason; nullopt when the status names no subtask.
std::optional<exs2d::coordination::v1::PlanRoundFailure> PlanRoundFailureFromStatus(
    const absl::Status& status);

// The status a failed PlanRound answers with. A planning budget that ran out (DEADLINE_EXCEEDED from the
// motion planner) while the call itself still had time (`call_time_left`) is ABORTED, "planning budget of
// <budget> s ran out: ...", payloads kept: gRPC's DEADLINE_EXCEEDED means the call's deadline passed, and
// callers rightly treat that as a dependency that did not answer (the orchestrator retried it as an outage
// and then failed the whole task, bench-200 seeds 3145 and 3146 under load), whereas this is one round's
// planning failure that the next round may not repeat. Any other status is returned unchanged.
absl::Status PlanRoundStatusForCaller(const absl::Status& status, absl::Duration call_time_left,
                                      double budget_s);

// Trailing-metadata key of the serialized PlanRoundFailure of a failed PlanRound call.
inline constexpr char kPlanRoundFailureMetadataKey[] = "exs2d-plan-round-failure-bin";

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_COORDINATION_CONVERSIONS_H_
