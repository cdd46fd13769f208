// exs2d_calibrate: calibrates the cell camera with a ChArUco board (README.md in this folder).
//
//   exs2d_calibrate intrinsics --images=v1.png,v2.png,... --out=intrinsics.yaml
//   exs2d_calibrate extrinsics --intrinsics=intrinsics.yaml --image=table.png
//                              --board_in_world=x,y,z,yaw_deg --out=camera_block.yaml
//   exs2d_calibrate capture    --gateway=host:port --arm=left --poses=poses.yaml --views_dir=DIR
//                              [--joint_speed_deg_s=10 --settle_s=0.5 --tls_ca=F --tls_cert=F --tls_key=F
//                               --token_file=F]
//   exs2d_calibrate handeye    --intrinsics=intrinsics.yaml --views=views.yaml
//                              [--base_in_world=x,y,z,yaw_deg] --out=camera_block.yaml
//
// capture moves the arm through poses.yaml (a list of {joints_deg: [...]} or {joints_rad: [...]}) by the arm
// gateway and writes DIR/views.yaml with the gateway's tool pose in the cell and one frame per pose
// (handeye_capture.h). views.yaml: a list of {image: <png>, tool_in_world: [x, y, z, qw, qx, qy, qz]} (what
// capture writes; the camera comes out in the cell) or of {image, flange_in_base: [...]} (meters; the flange
// pose the arm reported, e.g. `get_coords` converted; the camera comes out in the base, placed in the cell by
// --base_in_world), one key for every view. Board flags:
// --squares_x --squares_y --square_m --marker_m --dictionary. Prints reprojection errors; writes the cell
// file's camera block (extrinsics, handeye) or the intrinsics (intrinsics). Exit 0 on success, 1 on a
// calibration error (too few views, board not found, degenerate motions) with the reason, 2 on bad arguments.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/cell/cell_config.h"
#include "common/client/channel_factory.h"
#include "common/status/status_macros.h"
#include "tools/calibrate/camera_calibration.h"
#include "tools/calibrate/cell_file_update.h"
#include "tools/calibrate/handeye_capture.h"
#include "yaml-cpp/yaml.h"

ABSL_FLAG(std::string, images, "", "intrinsics: comma-separated board images");
ABSL_FLAG(std::string, image, "", "extrinsics: one image of the board lying at --board_in_world");
ABSL_FLAG(std::string, views, "",
          "handeye: YAML list of {image, tool_in_world: [x,y,z,qw,qx,qy,qz]} (capture's) or {image, "
          "flange_in_base}");
ABSL_FLAG(std::string, intrinsics, "", "extrinsics/handeye: the intrinsics file written by `intrinsics`");
ABSL_FLAG(std::string, board_in_world, "",
          "extrinsics: the board lying printed side up: its origin corner x,y,z (m) in the cell and the yaw (deg) of "
          "its x axis");
ABSL_FLAG(
    std::string, base_in_world, "",
    "handeye with flange_in_base views: the arm base pose in the cell, x,y,z (m),yaw (deg); default 0,0,0,0");
ABSL_FLAG(std::string, gateway, "", "capture: the arm gateway's address (host:port)");
ABSL_FLAG(std::string, arm, "", "capture: the arm carrying the board");
ABSL_FLAG(std::string, world_id, "", "capture: the gateway world (\"\" = its default world)");
ABSL_FLAG(std::string, poses, "", "capture: YAML list of {joints_deg: [...]} or {joints_rad: [...]}");
ABSL_FLAG(std::string, views_dir, "", "capture: the folder to write views.yaml and the frames into");
ABSL_FLAG(double, joint_speed_deg_s, 10.0, "capture: speed of the farthest-moving joint, (0, 57.3] deg/s");
ABSL_FLAG(double, settle_s, 0.5,
          "capture: wait after each move before reading the pose and the frame, [0, 10] s");
ABSL_FLAG(std::string, tls_ca, "", "capture: CA bundle of the gateway's certificate (TLS on when set)");
ABSL_FLAG(std::string, tls_cert, "", "capture: client certificate for mutual TLS (with --tls_key)");
ABSL_FLAG(std::string, tls_key, "", "capture: client key for mutual TLS");
ABSL_FLAG(std::string, token_file, "", "capture: file with the gateway's bearer token");
ABSL_FLAG(std::string, out, "", "output file (also printed)");
ABSL_FLAG(
    std::string, cell, "",
    "extrinsics/handeye: a cell file to update in place: its camera block's pose and intrinsics keys are "
    "replaced, its driver block, other sections and comments kept");
ABSL_FLAG(double, depth_min_m, 0.01, "depth_range_m written in the camera block");
ABSL_FLAG(double, depth_max_m, 10.0, "depth_range_m written in the camera block");
ABSL_FLAG(int, squares_x, 7, "board squares along x");
ABSL_FLAG(int, squares_y, 5, "board squares along y");
ABSL_FLAG(double, square_m, 0.04, "board square side (m)");
ABSL_FLAG(double, marker_m, 0.03, "board marker side (m)");
ABSL_FLAG(std::string, dictionary, "DICT_5X5_100", "ArUco dictionary");

namespace exs2d::calibrate {
namespace {

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "exs2d_calibrate: %s\n", message.c_str());
  return code;
}

absl::StatusOr<Eigen::Isometry3d> ParseXyzYaw(const std::string& flag, const std::string& text) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  double v[4];
  if (parts.size() != 4) return absl::InvalidArgumentError(absl::StrCat("--", flag, ": expected x,y,z,yaw_deg"));
  for (int i = 0; i < 4; ++i) {
    if (!absl::SimpleAtod(parts[i], &v[i])) {
      return absl::InvalidArgumentError(absl::StrCat("--", flag, ": '", parts[i], "' is not a number"));
    }
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  pose.linear() = Eigen::AngleAxisd(v[3] * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

absl::StatusOr<cv::Mat> ReadImage(const std::string& path) {
  cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) return absl::NotFoundError(absl::StrCat(path, ": cannot read the image"));
  return image;
}

absl::Status WriteOut(const std::string& text) {
  std::printf("%s", text.c_str());
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) return absl::OkStatus();
  std::ofstream file(out);
  file << text;
  if (!file) return absl::InternalError(absl::StrCat(out, ": cannot write"));
  std::fprintf(stderr, "wrote %s\n", out.c_str());
  return absl::OkStatus();
}

// The camera block, printed and written to --out, and into --cell's camera block when given. The updated cell
// file must still load as a cell file before it replaces the old one (written beside it, then renamed).
absl::Status WriteCameraBlock(const std::string& block) {
  RETURN_IF_ERROR(WriteOut(block));
  const std::string cell = absl::GetFlag(FLAGS_cell);
  if (cell.empty()) return absl::OkStatus();
  std::ifstream in(cell);
  if (!in) return absl::NotFoundError(absl::StrCat("--cell ", cell, ": cannot read"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  absl::StatusOr<std::string> updated = ReplaceCameraBlock(text, block);
  if (!updated.ok())
    return absl::InvalidArgumentError(absl::StrCat("--cell ", cell, ": ", updated.status().message()));
  const std::string dir = std::filesystem::path(cell).parent_path().string();
  if (absl::StatusOr<cell::CellConfig> parsed = cell::ParseCellConfig(*updated, dir.empty() ? "." : dir);
      !parsed.ok()) {
    return absl::InternalError(absl::StrCat(
        "--cell ", cell, ": the updated file does not load (left unchanged): ", parsed.status().message()));
  }
  const std::string tmp = cell + ".tmp";
  {
    std::ofstream file(tmp);
    file << *updated;
    if (!file) return absl::InternalError(absl::StrCat(tmp, ": cannot write"));
  }
  std::error_code error;
  std::filesystem::rename(tmp, cell, error);
  if (error) return absl::InternalError(absl::StrCat("--cell ", cell, ": ", error.message()));
  std::fprintf(stderr, "updated the camera block of %s\n", cell.c_str());
  return absl::OkStatus();
}

absl::StatusOr<PinholeIntrinsics> ReadIntrinsics(const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("--intrinsics: required (the file `intrinsics` wrote)");
  try {
    YAML::Node root = YAML::LoadFile(path);
    PinholeIntrinsics k;
    k.image_size = cv::Size(root["width_px"].as<int>(), root["height_px"].as<int>());
    k.camera_matrix = (cv::Mat_<double>(3, 3) << root["fx_px"].as<double>(), 0.0, root["cx_px"].as<double>(), 0.0,
                       root["fy_px"].as<double>(), root["cy_px"].as<double>(), 0.0, 0.0, 1.0);
    k.distortion = cv::Mat::zeros(1, 5, CV_64F);
    const YAML::Node distortion = root["distortion"];
    for (int i = 0; i < 5 && distortion.IsSequence() && i < static_cast<int>(distortion.size()); ++i) {
      k.distortion.at<double>(0, i) = distortion[i].as<double>();
    }
    return k;
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("--intrinsics ", path, ": ", e.what()));
  }
}

// poses.yaml: a list of {joints_deg: [...]} or {joints_rad: [...]}, one key per pose.
absl::StatusOr<std::vector<Eigen::VectorXd>> ReadPoses(const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("--poses: required (a YAML list of joint poses)");
  std::vector<Eigen::VectorXd> poses;
  try {
    const YAML::Node list = YAML::LoadFile(path);
    if (!list.IsSequence())
      return absl::InvalidArgumentError(absl::StrCat("--poses ", path, ": expected a YAML list"));
    for (size_t i = 0; i < list.size(); ++i) {
      const bool degrees = static_cast<bool>(list[i]["joints_deg"]);
      if (degrees == static_cast<bool>(list[i]["joints_rad"])) {
        return absl::InvalidArgumentError(
            absl::StrCat("--poses[", i, "]: give exactly one of joints_deg and joints_rad"));
      }
      const std::vector<double> joints =
          list[i][degrees ? "joints_deg" : "joints_rad"].as<std::vector<double>>();
      Eigen::VectorXd q =
          Eigen::Map<const Eigen::VectorXd>(joints.data(), static_cast<Eigen::Index>(joints.size()));
      poses.push_back(degrees ? Eigen::VectorXd(q * (M_PI / 180.0)) : q);
    }
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("--poses ", path, ": ", e.what()));
  }
  return poses;
}

int RunCapture() {
  if (absl::GetFlag(FLAGS_gateway).empty())
    return Fail(2, "--gateway: required (the arm gateway's host:port)");
  if (absl::GetFlag(FLAGS_views_dir).empty()) return Fail(2, "--views_dir: required");
  // The flag is in degrees, so its bound is said in degrees (the library's own check speaks rad/s).
  const double speed_deg_s = absl::GetFlag(FLAGS_joint_speed_deg_s);
  const double max_speed_deg_s = kMaxJointSpeedRadPerS * 180.0 / M_PI;
  if (!(speed_deg_s > 0.0 && speed_deg_s <= max_speed_deg_s)) {
    return Fail(2, absl::StrFormat("--joint_speed_deg_s must be in (0, %.1f] deg/s, got %g", max_speed_deg_s,
                                   speed_deg_s));
  }
  const double settle_s = absl::GetFlag(FLAGS_settle_s);
  if (!(settle_s >= 0.0 && settle_s <= 10.0)) {
    return Fail(2, absl::StrFormat("--settle_s must be in [0, 10] s, got %g", settle_s));
  }
  absl::StatusOr<std::vector<Eigen::VectorXd>> poses = ReadPoses(absl::GetFlag(FLAGS_poses));
  if (!poses.ok()) return Fail(2, std::string(poses.status().message()));
  ChannelOptions channel;
  channel.target = absl::GetFlag(FLAGS_gateway);
  channel.tls.enabled = !absl::GetFlag(FLAGS_tls_ca).empty();
  channel.tls.ca_file = absl::GetFlag(FLAGS_tls_ca);
  channel.tls.cert_file = absl::GetFlag(FLAGS_tls_cert);
  channel.tls.key_file = absl::GetFlag(FLAGS_tls_key);
  channel.token_file = absl::GetFlag(FLAGS_token_file);
  absl::StatusOr<std::shared_ptr<grpc::Channel>> connection = ChannelFactory::Create(channel);
  if (!connection.ok()) return Fail(2, std::string(connection.status().message()));
  std::unique_ptr<arm::v1::ArmGatewayService::Stub> gateway =
      arm::v1::ArmGatewayService::NewStub(*connection);
  HandEyeCaptureOptions options;
  options.arm = absl::GetFlag(FLAGS_arm);
  options.world_id = absl::GetFlag(FLAGS_world_id);
  options.joint_speed_rad_per_s = speed_deg_s * M_PI / 180.0;
  options.settle = absl::Seconds(settle_s);
  absl::StatusOr<std::vector<HandEyeView>> views = CaptureHandEyeViews(*gateway, options, *poses);
  if (!views.ok()) {
    return Fail(absl::IsInvalidArgument(views.status()) ? 2 : 1, std::string(views.status().message()));
  }
  if (absl::Status written = WriteHandEyeViews(absl::GetFlag(FLAGS_views_dir), *views); !written.ok()) {
    return Fail(1, std::string(written.message()));
  }
  std::fprintf(stderr, "captured %zu views into %s/views.yaml\n", views->size(),
               absl::GetFlag(FLAGS_views_dir).c_str());
  return 0;
}

int Run(const std::string& command, const CharucoBoard& board) {
  if ((command == "capture" || command == "intrinsics") && !absl::GetFlag(FLAGS_cell).empty()) {
    return Fail(
        2, absl::StrCat("--cell: ", command, " writes no camera block; give it to extrinsics or handeye"));
  }
  if (command == "capture") return RunCapture();
  if (command == "intrinsics") {
    std::vector<BoardObservation> views;
    cv::Size size;
    for (absl::string_view path : absl::StrSplit(absl::GetFlag(FLAGS_images), ',', absl::SkipEmpty())) {
      absl::StatusOr<cv::Mat> image = ReadImage(std::string(path));
      if (!image.ok()) return Fail(1, std::string(image.status().message()));
      size = image->size();
      absl::StatusOr<BoardObservation> seen = board.Detect(*image);
      if (!seen.ok()) return Fail(1, absl::StrCat(path, ": ", seen.status().message()));
      views.push_back(*seen);
    }
    absl::StatusOr<IntrinsicsResult> result = CalibrateIntrinsics(board, views, size);
    if (!result.ok()) return Fail(1, std::string(result.status().message()));
    const cv::Mat& k = result->intrinsics.camera_matrix;
    const cv::Mat& d = result->intrinsics.distortion;
    std::fprintf(stderr, "intrinsics from %d views: RMS reprojection error %.3f px\n", result->views,
                 result->rms_reprojection_px);
    const std::string text = absl::StrFormat(
        "width_px: %d\nheight_px: %d\nfx_px: %.4f\nfy_px: %.4f\ncx_px: %.4f\ncy_px: %.4f\n"
        "distortion: [%.6g, %.6g, %.6g, %.6g, %.6g]\nrms_reprojection_px: %.4f\n",
        size.width, size.height, k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2),
        d.at<double>(0, 0), d.at<double>(0, 1), d.at<double>(0, 2), d.at<double>(0, 3), d.at<double>(0, 4),
        result->rms_reprojection_px);
    return WriteOut(text).ok() ? 0 : 1;
  }
  absl::StatusOr<PinholeIntrinsics> intrinsics = ReadIntrinsics(absl::GetFlag(FLAGS_intrinsics));
  if (!intrinsics.ok()) return Fail(2, std::string(intrinsics.status().message()));
  if (command == "extrinsics") {
    absl::StatusOr<Eigen::Isometry3d> board_in_world = ParseXyzYaw("board_in_world", absl::GetFlag(FLAGS_board_in_world));
    if (!board_in_world.ok()) return Fail(2, std::string(board_in_world.status().message()));
    // Printed side up: the board's z (into the board) points down.
    board_in_world->linear() = board_in_world->linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
    absl::StatusOr<cv::Mat> image = ReadImage(absl::GetFlag(FLAGS_image));
    if (!image.ok()) return Fail(1, std::string(image.status().message()));
    absl::StatusOr<BoardObservation> seen = board.Detect(*image);
    if (!seen.ok()) return Fail(1, std::string(seen.status().message()));
    absl::StatusOr<BoardPose> pose = EstimateBoardPose(board, *seen, *intrinsics);
    if (!pose.ok()) return Fail(1, std::string(pose.status().message()));
    std::fprintf(stderr, "board pose: %zu corners, RMS reprojection error %.3f px\n", seen->ids.size(),
                 pose->rms_reprojection_px);
    const std::string comment = absl::StrFormat("exs2d_calibrate extrinsics: %zu corners, RMS %.3f px",
                                                seen->ids.size(), pose->rms_reprojection_px);
    if (absl::Status written = WriteCameraBlock(
            CameraBlockYaml(CameraInWorldFromBoard(*board_in_world, pose->board_in_camera), *intrinsics,
                            absl::GetFlag(FLAGS_depth_min_m), absl::GetFlag(FLAGS_depth_max_m), comment));
        !written.ok()) {
      return Fail(1, std::string(written.message()));
    }
    return 0;
  }
  if (command == "handeye") {
    std::vector<Eigen::Isometry3d> tools, boards;
    std::string pose_key;
    double worst_px = 0.0;
    try {
      const YAML::Node views = YAML::LoadFile(absl::GetFlag(FLAGS_views));
      if (!views.IsSequence()) return Fail(2, "--views: expected a YAML list");
      for (size_t i = 0; i < views.size(); ++i) {
        const std::string key = views[i]["tool_in_world"] ? "tool_in_world" : "flange_in_base";
        if (pose_key.empty()) pose_key = key;
        if (key != pose_key || (views[i]["tool_in_world"] && views[i]["flange_in_base"])) {
          return Fail(2, absl::StrCat("--views[", i,
                                      "]: every view gives the same one of tool_in_world and "
                                      "flange_in_base (view 0 gives ",
                                      pose_key, ")"));
        }
        const std::vector<double> f = views[i][key].as<std::vector<double>>();
        if (f.size() != 7) return Fail(2, absl::StrCat("--views[", i, "].", key, ": expected 7 numbers"));
        Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
        tool.translation() = Eigen::Vector3d(f[0], f[1], f[2]);
        tool.linear() = Eigen::Quaterniond(f[3], f[4], f[5], f[6]).normalized().toRotationMatrix();
        // A relative image path is the views file's neighbour (capture writes them side by side).
        std::filesystem::path image = views[i]["image"].as<std::string>();
        if (image.is_relative())
          image = std::filesystem::path(absl::GetFlag(FLAGS_views)).parent_path() / image;
        absl::StatusOr<cv::Mat> gray = ReadImage(image.string());
        if (!gray.ok()) return Fail(1, std::string(gray.status().message()));
        absl::StatusOr<BoardObservation> seen = board.Detect(*gray);
        if (!seen.ok()) return Fail(1, absl::StrCat("view ", i, ": ", seen.status().message()));
        absl::StatusOr<BoardPose> pose = EstimateBoardPose(board, *seen, *intrinsics);
        if (!pose.ok()) return Fail(1, absl::StrCat("view ", i, ": ", pose.status().message()));
        worst_px = std::max(worst_px, pose->rms_reprojection_px);
        tools.push_back(tool);
        boards.push_back(pose->board_in_camera);
      }
    } catch (const YAML::Exception& e) {
      return Fail(2, absl::StrCat("--views: ", e.what()));
    }
    // Tool poses in the cell give the camera in the cell; flange poses in the base, the camera in the base.
    const std::string base_flag = absl::GetFlag(FLAGS_base_in_world);
    if (pose_key == "tool_in_world" && !base_flag.empty()) {
      return Fail(2, "--base_in_world: the views give tool_in_world (the cell frame already); leave it out");
    }
    absl::StatusOr<Eigen::Isometry3d> base_in_world =
        ParseXyzYaw("base_in_world", base_flag.empty() ? "0,0,0,0" : base_flag);
    if (!base_in_world.ok()) return Fail(2, std::string(base_in_world.status().message()));
    absl::StatusOr<HandEyeResult> result = HandEyeCameraInBase(tools, boards);
    if (!result.ok()) return Fail(1, std::string(result.status().message()));
    std::fprintf(
        stderr,
        "hand-eye from %zu poses: worst board RMS reprojection %.3f px; board-on-tool consistency %.2f mm "
        "/ %.3f deg\n",
        tools.size(), worst_px, result->max_translation_residual_m * 1e3,
        result->max_rotation_residual_rad * 180.0 / M_PI);
    const std::string comment =
        absl::StrFormat("exs2d_calibrate handeye: %zu poses, worst RMS %.3f px, consistency %.2f mm",
                        tools.size(), worst_px, result->max_translation_residual_m * 1e3);
    if (absl::Status written = WriteCameraBlock(CameraBlockYaml(*base_in_world * result->camera_in_base,
                                                                *intrinsics, absl::GetFlag(FLAGS_depth_min_m),
                                                                absl::GetFlag(FLAGS_depth_max_m), comment));
        !written.ok()) {
      return Fail(1, std::string(written.message()));
    }
    return 0;
  }
  return Fail(2, absl::StrCat("unknown command '", command, "' (intrinsics, extrinsics, capture, handeye)"));
}

}  // namespace
}  // namespace exs2d::calibrate

int main(int argc, char** argv) {
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  if (args.size() != 2) {
    std::fprintf(stderr,
                 "usage: exs2d_calibrate intrinsics|extrinsics|capture|handeye [flags] (--helpfull)\n");
    return 2;
  }
  exs2d::calibrate::CharucoBoardSpec spec;
  spec.squares_x = absl::GetFlag(FLAGS_squares_x);
  spec.squares_y = absl::GetFlag(FLAGS_squares_y);
  spec.square_m = absl::GetFlag(FLAGS_square_m);
  spec.marker_m = absl::GetFlag(FLAGS_marker_m);
  spec.dictionary = absl::GetFlag(FLAGS_dictionary);
  absl::StatusOr<exs2d::calibrate::CharucoBoard> board = exs2d::calibrate::CharucoBoard::Create(spec);
  if (!board.ok()) {
    std::fprintf(stderr, "exs2d_calibrate: %s\n", std::string(board.status().message()).c_str());
    return 2;
  }
  return exs2d::calibrate::Run(args[1], *board);
}
