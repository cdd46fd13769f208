// exs2d.coordination.v1 / exs2d.common.v1 messages <-> the scheduler's and round planner's plain types. The only
// place in the coordinator where protobuf types meet planning types.
#ifndef EXS2D_SERVICES_COORDINATOR_COORDINATION_CONVERSIONS_H_
#define EXS2D_SERVICES_COORDINATOR_COORDINATION_CONVERSIONS_H_

#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/robot/collision_types.h"
#include "exs2d/coordination/v1/coordination.pb.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

absl::StatusOr<AllocationMode> FromProto(exs2d::coordination::v1::AllocationMode mode);
absl::StatusOr<std::string> FromProto(exs2d::coordination::v1::Planner planner);

absl::StatusOr<std::vector<robot::BoxObstacle>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::Box>& boxes, const std::string& field);

// Actions, with the picked and target scene boxes found by geometry: the picked box is the one whose footprint
// holds the pick position and whose top is within 3 cm of it; the target box the one whose footprint holds the
// place position.
absl::StatusOr<std::vector<PickPlaceAction>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::GroundedAction>& actions,
    const std::vector<robot::BoxObstacle>& scene_boxes);

absl::StatusOr<std::vector<ArmJointState>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::ArmState>& arms, const std::set<std::string>& excluded);

// `relay_action`: the executed relay leg when action.relay() (its place is the relay point), else null; a
// relay assignment has relay = true and relay_place_pose = the top-down tool pose at that release.
exs2d::coordination::v1::Assignment ToProto(const ScheduledAction& action,
                                            const PickPlaceAction* relay_action = nullptr);
exs2d::common::v1::DualArmTrajectory ToProto(const DualArmTrajectory& trajectory, const ScheduledRound& round);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_COORDINATION_CONVERSIONS_H_
