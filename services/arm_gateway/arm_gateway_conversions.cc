#include "services/arm_gateway/arm_gateway_conversions.h"

#include "absl/strings/str_cat.h"
#include "common/domain_proto/proto_domain.h"
#include "common/geometry/proto_geometry.h"
#include "common/observation/proto_observation.h"
#include "common/status/status_macros.h"
#include "google/protobuf/util/time_util.h"

namespace exs2d::arm_gateway {
namespace {

using ::google::protobuf::util::TimeUtil;

// The raw bytes of `mat` (rows packed) into `image`, in one copy.
void SetRawImage(const cv::Mat& mat, common::v1::ImageEncoding encoding, common::v1::Image* image) {
  image->set_width(static_cast<uint32_t>(mat.cols));
  image->set_height(static_cast<uint32_t>(mat.rows));
  image->set_encoding(encoding);
  const size_t row_bytes = mat.cols * mat.elemSize();
  std::string* data = image->mutable_data();
  if (mat.isContinuous()) {
    data->assign(reinterpret_cast<const char*>(mat.data), row_bytes * mat.rows);
    return;
  }
  data->clear();
  data->reserve(row_bytes * mat.rows);
  for (int r = 0; r < mat.rows; ++r) data->append(reinterpret_cast<const char*>(mat.ptr(r)), row_bytes);
}

// RAW_RGB8 colour and RAW_DEPTH_F32 depth, the closed loop's default: the same message observation::Encode
// builds (test/arm_gateway_conversions_test.cc holds them equal), but each image is copied once instead of
// three times (pack, then two string copies), which matters for a 2.1 MB frame on every round.
// Only for images observation::Encode would accept as they are; anything else goes through it, for its errors.
bool RawEncodable(const cv::Mat& mat, int type) {
  const ImageLimits limits;
  return !mat.empty() && mat.dims == 2 && mat.type() == type && int64_t{mat.cols} * mat.rows <= limits.max_pixels &&
         static_cast<int64_t>(mat.total() * mat.elemSize()) <= limits.max_bytes;
}

common::v1::Observation RawObservation(const CapturedFrame& frame, const std::string& cell_id,
                                       const std::string& world_id) {
  common::v1::Observation out;
  SetRawImage(frame.color_rgb8, common::v1::IMAGE_ENCODING_RAW_RGB8, out.mutable_color());
  SetRawImage(frame.depth_m, common::v1::IMAGE_ENCODING_RAW_DEPTH_F32, out.mutable_depth());
  *out.mutable_intrinsics() = geometry::ToProto(frame.intrinsics);
  *out.mutable_camera_pose() = geometry::ToProto(frame.camera_in_world);
  *out.mutable_capture_time() = TimeUtil::MicrosecondsToTimestamp(absl::ToUnixMicros(frame.capture_time));
  out.set_cell_id(cell_id);
  out.set_world_id(world_id);
  return out;
}

}  // namespace

common::v1::ArmState ToProto(const ArmStatus& status) {
  common::v1::ArmState out;
  out.set_name(status.name);
  for (const std::string& name : status.joint_names) out.add_joint_names(name);
  for (int i = 0; i < status.joint_positions_rad.size(); ++i) out.add_joint_positions_rad(status.joint_positions_rad[i]);
  for (int i = 0; i < status.joint_velocities_rad_per_s.size(); ++i) {
    out.add_joint_velocities_rad_per_s(status.joint_velocities_rad_per_s[i]);
  }
  *out.mutable_tool_pose() = geometry::ToProto(status.tool_pose_world);
  switch (status.gripper) {
    case GripperStatus::kReleased:
      out.set_gripper(common::v1::GRIPPER_STATE_RELEASED);
      break;
    case GripperStatus::kSuctionOn:
      out.set_gripper(common::v1::GRIPPER_STATE_SUCTION_ON);
      break;
    case GripperStatus::kHolding:
      out.set_gripper(common::v1::GRIPPER_STATE_HOLDING);
      break;
  }
  out.set_held_object_id(status.held_object_id);
  out.set_moving(status.moving);
  out.mutable_fault()->set_faulted(status.faulted || status.e_stopped);
  out.mutable_fault()->set_e_stopped(status.e_stopped);
  out.mutable_fault()->set_reason(status.fault_reason);
  return out;
}

arm::v1::ArmOutcome ToProto(ArmOutcome outcome) {
  switch (outcome) {
    case ArmOutcome::kCompleted:
      return arm::v1::ARM_OUTCOME_COMPLETED;
    case ArmOutcome::kStopped:
      return arm::v1::ARM_OUTCOME_STOPPED;
    case ArmOutcome::kFaulted:
      return arm::v1::ARM_OUTCOME_FAULTED;
    case ArmOutcome::kIdle:
      return arm::v1::ARM_OUTCOME_IDLE;
  }
  return arm::v1::ARM_OUTCOME_UNSPECIFIED;
}

arm::v1::RoundResult ToProto(const RoundResult& result) {
  arm::v1::RoundResult out;
  for (const ArmRoundResult& arm : result.arms) {
    arm::v1::ArmRoundResult* a = out.add_arms();
    a->set_arm(arm.arm);
    a->set_outcome(ToProto(arm.outcome));
    a->set_holding_object(arm.holding_object);
    a->set_held_object_id(arm.held_object_id);
    a->set_reason(arm.reason);
    *a->mutable_final_state() = ToProto(arm.final_state);
  }
  out.set_motion_time_s(result.motion_time_s);
  out.set_settle_time_s(result.settle_time_s);
  return out;
}

arm::v1::RoundProgress ToProto(const RoundProgress& progress) {
  arm::v1::RoundProgress out;
  out.set_elapsed_s(progress.elapsed_s);
  for (const ArmStatus& arm : progress.arms) *out.add_arms() = ToProto(arm);
  return out;
}

absl::StatusOr<RoundCommand> FromProto(const common::v1::DualArmTrajectory& trajectory,
                                       const std::map<std::string, std::vector<std::string>>& joint_names,
                                       double settle_timeout_s) {
  RoundCommand out;
  if (settle_timeout_s > 0) out.settle_timeout_s = settle_timeout_s;
  for (int a = 0; a < trajectory.arms_size(); ++a) {
    const common::v1::ArmTrajectory& in = trajectory.arms(a);
    const std::string field = absl::StrCat("trajectory.arms[", a, "]");
    auto names = joint_names.find(in.arm());
    if (names == joint_names.end()) {
      return absl::NotFoundError(absl::StrCat(field, ".arm: unknown arm \"", in.arm(), "\""));
    }
    if (in.joint_names_size() > 0 &&
        std::vector<std::string>(in.joint_names().begin(), in.joint_names().end()) != names->second) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".joint_names: must be empty or the arm's joint order"));
    }
    ArmMotion motion;
    motion.arm = in.arm();
    motion.subtask_id = in.subtask_id();
    motion.pick_object_id = in.pick_object_id();
    motion.place_object_id = in.place_object_id();
    for (int k = 0; k < in.points_size(); ++k) {
      const common::v1::JointTrajectoryPoint& p = in.points(k);
      TrajectoryWaypoint w;
      w.time_s = p.time_from_start_s();
      w.positions_rad = Eigen::Map<const Eigen::VectorXd>(p.positions_rad().data(), p.positions_rad_size());
      motion.waypoints.push_back(std::move(w));
    }
    for (int g = 0; g < in.gripper_events_size(); ++g) {
      const common::v1::GripperEvent& e = in.gripper_events(g);
      if (e.command() != common::v1::GRIPPER_COMMAND_SUCTION_ON &&
          e.command() != common::v1::GRIPPER_COMMAND_SUCTION_OFF) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".gripper_events[", g, "].command: unspecified"));
      }
      motion.gripper_actions.push_back({e.time_from_start_s(), e.command() == common::v1::GRIPPER_COMMAND_SUCTION_ON});
    }
    out.arms.push_back(std::move(motion));
  }
  return out;
}

absl::StatusOr<common::v1::Observation> ToProto(const CapturedFrame& frame, common::v1::ImageEncoding color,
                                                common::v1::ImageEncoding depth, const std::string& cell_id,
                                                const std::string& world_id) {
  // Lossless by default: the colour grounding reads zones from must be the colour every client sees, and the
  // orchestrator asks for RAW_RGB8 (JPEG shifted zone colours enough to misread them, issue 20).
  if (color == common::v1::IMAGE_ENCODING_UNSPECIFIED) color = kDefaultCaptureColorEncoding;
  if (depth == common::v1::IMAGE_ENCODING_UNSPECIFIED) depth = common::v1::IMAGE_ENCODING_RAW_DEPTH_F32;
  ASSIGN_OR_RETURN(ImageEncoding color_encoding, observation::FromProto(color, "color_encoding"));
  ASSIGN_OR_RETURN(ImageEncoding depth_encoding, observation::FromProto(depth, "depth_encoding"));
  if (color_encoding == ImageEncoding::kRawDepthF32 || color_encoding == ImageEncoding::kRawDepthU16Mm) {
    return absl::InvalidArgumentError("color_encoding: must be JPEG, PNG or RAW_RGB8");
  }
  if (depth_encoding == ImageEncoding::kJpeg || depth_encoding == ImageEncoding::kRawRgb8) {
    return absl::InvalidArgumentError("depth_encoding: must be RAW_DEPTH_F32, RAW_DEPTH_U16_MM or PNG");
  }
  if (color_encoding == ImageEncoding::kRawRgb8 && depth_encoding == ImageEncoding::kRawDepthF32 &&
      RawEncodable(frame.color_rgb8, CV_8UC3) && RawEncodable(frame.depth_m, CV_32FC1)) {
    return RawObservation(frame, cell_id, world_id);
  }
  observation::RgbdObservation stamped = frame;  // cv::Mat headers: the pixels are shared, not copied.
  stamped.cell_id = cell_id;
  stamped.world_id = world_id;
  return observation::Encode(stamped, color_encoding, depth_encoding);
}

common::v1::EndEffector ToProto(const cell::EndEffectorConfig& effector) {
  common::v1::EndEffector out;
  if (!effector.is_parallel_gripper()) {
    out.set_type(common::v1::END_EFFECTOR_TYPE_SUCTION);
    return out;
  }
  const cell::ParallelGripperConfig& gripper = effector.gripper;
  out.set_type(common::v1::END_EFFECTOR_TYPE_PARALLEL_GRIPPER);
  out.set_stroke_m(gripper.stroke_m);
  out.set_finger_length_m(gripper.finger_length_m);
  out.set_finger_width_m(gripper.finger_width_m);
  out.set_finger_thickness_m(gripper.finger_thickness_m);
  out.set_grasp_depth_m(gripper.grasp_depth_m);
  return out;
}

void ToProto(const EpisodeInfo& episode, arm::v1::ResetWorldResponse* response) {
  response->set_instruction(episode.instruction);
  *response->mutable_ground_truth() = domain::ToProto(episode.ground_truth);
  response->set_max_rounds(static_cast<uint32_t>(episode.max_rounds));
}

void ToProto(const EpisodeScore& score, arm::v1::EvaluateWorldResponse* response) {
  response->set_reward(score.reward);
  for (const GoalScore& goal : score.goals) {
    arm::v1::GoalResult* g = response->add_goals();
    g->set_object_id(goal.object_id);
    g->set_credit(goal.credit);
    g->set_weight(goal.weight);
    g->set_satisfied(goal.satisfied);
    g->set_detail(goal.detail);
  }
}

void ToProto(const WorldTruth& truth, arm::v1::GetWorldTruthResponse* response) {
  *response->mutable_scene() = domain::ToProto(truth.scene);
  if (!truth.has_action) return;
  arm::v1::OracleAction* a = response->mutable_action();
  a->set_subtask_id(truth.action.subtask_id);
  a->set_object_id(truth.action.object_id);
  a->set_target_object_id(truth.action.target_object_id);
  a->mutable_pick_position_m()->set_x(truth.action.pick_position_m.x());
  a->mutable_pick_position_m()->set_y(truth.action.pick_position_m.y());
  a->mutable_pick_position_m()->set_z(truth.action.pick_position_m.z());
  a->set_pick_yaw_rad(truth.action.pick_yaw_rad);
  a->mutable_place_position_m()->set_x(truth.action.place_position_m.x());
  a->mutable_place_position_m()->set_y(truth.action.place_position_m.y());
  a->mutable_place_position_m()->set_z(truth.action.place_position_m.z());
  a->set_place_yaw_rad(truth.action.place_yaw_rad);
}

}  // namespace exs2d::arm_gateway
