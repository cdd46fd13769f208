#include "tools/calibrate/handeye_capture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "common/client/call_context.h"
#include "common/geometry/proto_geometry.h"
#include "common/grpc_status/grpc_status.h"
#include "common/observation/proto_observation.h"
#include "common/status/status_macros.h"
#include "tools/calibrate/camera_calibration.h"

namespace exs2d::calibrate {
namespace {

namespace v1 = ::exs2d::arm::v1;

constexpr double kMinMoveS = 0.5;

// The gateway's answer to `call`, its message prefixed with the call's name; OK stays OK.
absl::Status FromCall(absl::string_view call, const grpc::Status& status) {
  const absl::Status converted = FromGrpcStatus(status);
  if (converted.ok()) return converted;
  return absl::Status(converted.code(), absl::StrCat(call, ": ", converted.message()));
}

absl::Status CheckOptions(const HandEyeCaptureOptions& options, const std::vector<Eigen::VectorXd>& poses) {
  if (options.arm.empty()) return absl::InvalidArgumentError("arm: required (the arm carrying the board)");
  if (!(options.joint_speed_rad_per_s > 0.0 && options.joint_speed_rad_per_s <= kMaxJointSpeedRadPerS)) {
    return absl::InvalidArgumentError(absl::StrCat("joint_speed_rad_per_s must be in (0, ",
                                                   kMaxJointSpeedRadPerS, "], got ",
                                                   options.joint_speed_rad_per_s));
  }
  if (options.settle < absl::ZeroDuration() || options.settle > absl::Seconds(10)) {
    return absl::InvalidArgumentError(
        absl::StrCat("settle must be in [0, 10 s], got ", absl::FormatDuration(options.settle)));
  }
  if (options.call_timeout <= absl::ZeroDuration() || options.call_timeout > absl::Seconds(120)) {
    return absl::InvalidArgumentError(
        absl::StrCat("call_timeout must be in (0, 120 s], got ", absl::FormatDuration(options.call_timeout)));
  }
  if (poses.size() < static_cast<size_t>(kMinHandEyePoses) ||
      poses.size() > static_cast<size_t>(kMaxHandEyePoses)) {
    return absl::InvalidArgumentError(absl::StrCat("poses: ", kMinHandEyePoses, " to ", kMaxHandEyePoses,
                                                   " joint poses are needed, got ", poses.size()));
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].size() == 0 || !poses[i].allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("poses[", i, "]: every joint must be a finite number"));
    }
  }
  return absl::OkStatus();
}

Eigen::VectorXd Joints(const common::v1::ArmState& state) {
  return Eigen::Map<const Eigen::VectorXd>(state.joint_positions_rad().data(),
                                           state.joint_positions_rad_size());
}

absl::StatusOr<common::v1::ArmState> ArmState(v1::ArmGatewayService::StubInterface& gateway,
                                              const HandEyeCaptureOptions& options) {
  v1::GetArmStateRequest request;
  request.set_world_id(options.world_id);
  request.set_arm(options.arm);
  v1::GetArmStateResponse response;
  std::unique_ptr<grpc::ClientContext> context = NewClientContext(options.call_timeout);
  RETURN_IF_ERROR(FromCall("GetArmState", gateway.GetArmState(context.get(), request, &response)));
  return response.state();
}

// One straight joint-space move from `from` to `to`, its farthest joint at the option's speed.
v1::ExecuteRoundRequest MoveRequest(const HandEyeCaptureOptions& options, size_t index,
                                    const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
  const double duration_s =
      std::max(kMinMoveS, (to - from).cwiseAbs().maxCoeff() / options.joint_speed_rad_per_s);
  v1::ExecuteRoundRequest request;
  request.set_world_id(options.world_id);
  request.set_round_id(absl::StrCat("calibrate/handeye/", index));
  common::v1::DualArmTrajectory& trajectory = *request.mutable_trajectory();
  trajectory.set_duration_s(duration_s);
  common::v1::ArmTrajectory& arm = *trajectory.add_arms();
  arm.set_arm(options.arm);
  for (const auto& [time_s, joints] : {std::pair{0.0, &from}, std::pair{duration_s, &to}}) {
    common::v1::JointTrajectoryPoint& point = *arm.add_points();
    point.set_time_from_start_s(time_s);
    point.mutable_positions_rad()->Add(joints->data(), joints->data() + joints->size());
  }
  return request;
}

absl::Status Move(v1::ArmGatewayService::StubInterface& gateway, const HandEyeCaptureOptions& options,
                  const v1::ExecuteRoundRequest& request) {
  std::unique_ptr<grpc::ClientContext> context =
      NewClientContext(options.call_timeout + absl::Seconds(request.trajectory().duration_s()));
  std::unique_ptr<grpc::ClientReaderInterface<v1::ExecuteRoundResponse>> stream =
      gateway.ExecuteRound(context.get(), request);
  v1::ExecuteRoundResponse event;
  std::optional<v1::RoundResult> result;
  while (stream->Read(&event)) {
    if (event.has_result()) result = event.result();
  }
  RETURN_IF_ERROR(FromCall("ExecuteRound", stream->Finish()));
  if (!result.has_value()) return absl::AbortedError("ExecuteRound: the stream ended without a result");
  for (const v1::ArmRoundResult& arm : result->arms()) {
    if (arm.arm() != options.arm) continue;
    if (arm.outcome() == v1::ARM_OUTCOME_COMPLETED) return absl::OkStatus();
    return absl::AbortedError(
        absl::StrCat("the move did not complete: ", v1::ArmOutcome_Name(arm.outcome()),
                     arm.reason().empty() ? "" : absl::StrCat(" (", arm.reason(), ")")));
  }
  return absl::AbortedError(absl::StrCat("the round's result has no entry for arm '", options.arm, "'"));
}

absl::StatusOr<cv::Mat> CaptureColor(v1::ArmGatewayService::StubInterface& gateway,
                                     const HandEyeCaptureOptions& options) {
  v1::CaptureRequest request;
  request.set_world_id(options.world_id);
  request.set_color_encoding(
      common::v1::IMAGE_ENCODING_RAW_RGB8);  // Lossless: the corners are found to 0.1 px.
  v1::CaptureResponse response;
  std::unique_ptr<grpc::ClientContext> context = NewClientContext(options.call_timeout);
  RETURN_IF_ERROR(FromCall("Capture", gateway.Capture(context.get(), request, &response)));
  return observation::DecodeColor(response.observation(), "Capture.observation");
}

absl::StatusOr<HandEyeView> ViewAt(v1::ArmGatewayService::StubInterface& gateway,
                                   const HandEyeCaptureOptions& options, size_t index,
                                   const Eigen::VectorXd& pose) {
  ASSIGN_OR_RETURN(common::v1::ArmState before, ArmState(gateway, options));
  if (before.fault().faulted()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the arm is faulted (", before.fault().reason(), "): ResetFault first"));
  }
  const Eigen::VectorXd from = Joints(before);
  if (from.size() != pose.size()) {
    return absl::InvalidArgumentError(absl::StrCat("poses[", index, "] has ", pose.size(), " joints; arm '",
                                                   options.arm, "' has ", from.size()));
  }
  RETURN_IF_ERROR(Move(gateway, options, MoveRequest(options, index, from, pose)));
  std::this_thread::sleep_for(absl::ToChronoNanoseconds(options.settle));
  ASSIGN_OR_RETURN(common::v1::ArmState after, ArmState(gateway, options));
  HandEyeView view;
  view.joints_rad = Joints(after);
  if (view.joints_rad.size() != pose.size() ||
      (view.joints_rad - pose).cwiseAbs().maxCoeff() > kReachedToleranceRad) {
    return absl::FailedPreconditionError(
        absl::StrCat("the arm reports joints [", absl::StrJoin(after.joint_positions_rad(), ", "),
                     "] after the move, not the pose within ", kReachedToleranceRad, " rad"));
  }
  ASSIGN_OR_RETURN(view.tool_in_world, geometry::FromProto(after.tool_pose(), "GetArmState.state.tool_pose"));
  ASSIGN_OR_RETURN(view.color_rgb8, CaptureColor(gateway, options));
  return view;
}

}  // namespace

absl::StatusOr<std::vector<HandEyeView>> CaptureHandEyeViews(v1::ArmGatewayService::StubInterface& gateway,
                                                             const HandEyeCaptureOptions& options,
                                                             const std::vector<Eigen::VectorXd>& poses) {
  RETURN_IF_ERROR(CheckOptions(options, poses));
  std::vector<HandEyeView> views;
  for (size_t i = 0; i < poses.size(); ++i) {
    absl::StatusOr<HandEyeView> view = ViewAt(gateway, options, i, poses[i]);
    if (!view.ok()) {
      return absl::Status(view.status().code(), absl::StrCat("pose ", i, ": ", view.status().message()));
    }
    views.push_back(*std::move(view));
  }
  return views;
}

absl::Status WriteHandEyeViews(const std::string& folder, const std::vector<HandEyeView>& views) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error)
    return absl::InternalError(absl::StrCat(folder, ": cannot create the folder: ", error.message()));
  std::string yaml =
      "# exs2d_calibrate capture: tool poses in the cell frame (GetArmState), one frame each.\n";
  for (size_t i = 0; i < views.size(); ++i) {
    const HandEyeView& view = views[i];
    const std::string image = absl::StrFormat("view_%02d.png", i);
    cv::Mat bgr;
    cv::cvtColor(view.color_rgb8, bgr, cv::COLOR_RGB2BGR);
    const std::string path = (std::filesystem::path(folder) / image).string();
    if (!cv::imwrite(path, bgr)) return absl::InternalError(absl::StrCat(path, ": cannot write"));
    const Eigen::Vector3d p = view.tool_in_world.translation();
    const Eigen::Quaterniond q(view.tool_in_world.linear());
    absl::StrAppend(
        &yaml, absl::StrFormat("- image: %s\n  tool_in_world: [%.6f, %.6f, %.6f, %.9f, %.9f, %.9f, %.9f]\n",
                               image, p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()));
    absl::StrAppend(
        &yaml, "  joints_rad: [",
        absl::StrJoin(view.joints_rad.data(), view.joints_rad.data() + view.joints_rad.size(), ", ",
                      [](std::string* out, double v) { absl::StrAppend(out, absl::StrFormat("%.6f", v)); }),
        "]\n");
  }
  const std::string path = (std::filesystem::path(folder) / "views.yaml").string();
  std::ofstream file(path);
  file << yaml;
  if (!file) return absl::InternalError(absl::StrCat(path, ": cannot write"));
  return absl::OkStatus();
}

}  // namespace exs2d::calibrate
