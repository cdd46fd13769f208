// exs2d.arm.v1 / exs2d.common.v1 messages <-> the plain types of arm_backend.h. The only place in the arm
// gateway where protobuf types meet backend types. Conversions from the wire validate shape (names, sizes,
// enum values) and name the field; the safety layer validates motion.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_ARM_GATEWAY_CONVERSIONS_H_
#define EXS2D_SERVICES_ARM_GATEWAY_ARM_GATEWAY_CONVERSIONS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/cell/cell_config.h"
#include "exs2d/arm/v1/arm_gateway.pb.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway {

common::v1::ArmState ToProto(const ArmStatus& status);
arm::v1::RoundResult ToProto(const RoundResult& result);
arm::v1::RoundProgress ToProto(const RoundProgress& progress);
arm::v1::ArmOutcome ToProto(ArmOutcome outcome);
// The cell file's end effector of one arm (GetCellModel's arms[].end_effector); lengths only for a gripper.
common::v1::EndEffector ToProto(const cell::EndEffectorConfig& effector);

// `joint_names` gives each arm's joint order; a trajectory that names its joints must name them in that order.
absl::StatusOr<RoundCommand> FromProto(const common::v1::DualArmTrajectory& trajectory,
                                       const std::map<std::string, std::vector<std::string>>& joint_names,
                                       double settle_timeout_s);

// The colour encoding of a Capture that leaves color_encoding unspecified: lossless RAW_RGB8, the orchestrator's
// default (loop.capture_color_encoding), so every client sees the colours the services ground on.
inline constexpr common::v1::ImageEncoding kDefaultCaptureColorEncoding = common::v1::IMAGE_ENCODING_RAW_RGB8;

// Encodes a captured frame as an observation (color RAW_RGB8 by default, depth RAW_DEPTH_F32 by default).
absl::StatusOr<common::v1::Observation> ToProto(const CapturedFrame& frame, common::v1::ImageEncoding color,
                                                common::v1::ImageEncoding depth, const std::string& cell_id,
                                                const std::string& world_id);

void ToProto(const EpisodeInfo& episode, arm::v1::ResetWorldResponse* response);
void ToProto(const EpisodeScore& score, arm::v1::EvaluateWorldResponse* response);
void ToProto(const WorldTruth& truth, arm::v1::GetWorldTruthResponse* response);

}  // namespace exs2d::arm_gateway

#endif  // EXS2D_SERVICES_ARM_GATEWAY_ARM_GATEWAY_CONVERSIONS_H_
