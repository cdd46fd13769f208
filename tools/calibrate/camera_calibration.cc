#include "tools/calibrate/camera_calibration.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace exs2d::calibrate {
namespace {

Eigen::Isometry3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat rotation;
  cv::Rodrigues(rvec, rotation);
  Eigen::Matrix3d r;
  cv::cv2eigen(rotation, r);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return pose;
}

double RotationAngle(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle(); }

}  // namespace

absl::StatusOr<IntrinsicsResult> CalibrateIntrinsics(const CharucoBoard& board,
                                                     const std::vector<BoardObservation>& views, cv::Size image_size) {
  if (static_cast<int>(views.size()) < kMinIntrinsicsViews) {
    return absl::InvalidArgumentError(absl::StrCat("too few views: ", views.size(), " board views, need at least ",
                                                   kMinIntrinsicsViews, " at different angles"));
  }
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<std::vector<int>> ids;
  for (const BoardObservation& view : views) {
    corners.push_back(view.corners_px);
    ids.push_back(view.ids);
  }
  IntrinsicsResult result;
  result.views = static_cast<int>(views.size());
  result.intrinsics.image_size = image_size;
  try {
    std::vector<cv::Mat> rvecs, tvecs;
    result.intrinsics.camera_matrix = cv::Mat::eye(3, 3, CV_64F);
    result.intrinsics.distortion = cv::Mat::zeros(1, 5, CV_64F);
    result.rms_reprojection_px =
        cv::aruco::calibrateCameraCharuco(corners, ids, board.board(), image_size, result.intrinsics.camera_matrix,
                                          result.intrinsics.distortion, rvecs, tvecs);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("calibrateCameraCharuco: ", e.what()));
  }
  return result;
}

absl::StatusOr<BoardPose> EstimateBoardPose(const CharucoBoard& board, const BoardObservation& view,
                                            const PinholeIntrinsics& intrinsics) {
  if (view.ids.size() < 4 || view.ids.size() != view.corners_px.size()) {
    return absl::InvalidArgumentError("board pose: need at least 4 corners with ids");
  }
  cv::Mat rvec, tvec;
  try {
    if (!cv::aruco::estimatePoseCharucoBoard(view.corners_px, view.ids, board.board(), intrinsics.camera_matrix,
                                             intrinsics.distortion, rvec, tvec)) {
      return absl::NotFoundError("board not found: the corners seen do not give a board pose");
    }
    // Refine with iterative PnP on the same corners.
    std::vector<cv::Point3f> object;
    for (int id : view.ids) object.push_back(board.board()->chessboardCorners[id]);
    cv::solvePnP(object, view.corners_px, intrinsics.camera_matrix, intrinsics.distortion, rvec, tvec, true,
                 cv::SOLVEPNP_ITERATIVE);
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object, rvec, tvec, intrinsics.camera_matrix, intrinsics.distortion, projected);
    double sum = 0.0;
    for (size_t i = 0; i < projected.size(); ++i) {
      const cv::Point2f d = projected[i] - view.corners_px[i];
      sum += d.dot(d);
    }
    BoardPose pose;
    pose.board_in_camera = FromRvecTvec(rvec, tvec);
    pose.rms_reprojection_px = std::sqrt(sum / projected.size());
    return pose;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("board pose: ", e.what()));
  }
}

Eigen::Isometry3d CameraInWorldFromBoard(const Eigen::Isometry3d& board_in_world,
                                         const Eigen::Isometry3d& board_in_camera) {
  return board_in_world * board_in_camera.inverse();
}

absl::StatusOr<HandEyeResult> HandEyeCameraInBase(const std::vector<Eigen::Isometry3d>& flange_in_base,
                                                  const std::vector<Eigen::Isometry3d>& board_in_camera,
                                                  double min_rotation_rad) {
  if (flange_in_base.size() != board_in_camera.size()) {
    return absl::InvalidArgumentError(absl::StrCat("hand-eye: ", flange_in_base.size(), " flange poses but ",
                                                   board_in_camera.size(), " board poses"));
  }
  if (static_cast<int>(flange_in_base.size()) < kMinHandEyePoses) {
    return absl::InvalidArgumentError(absl::StrCat("too few poses: ", flange_in_base.size(),
                                                   " arm poses, need at least ", kMinHandEyePoses));
  }
  // Degenerate motions: the relative rotations must be large enough and not all about one axis.
  std::vector<Eigen::Vector3d> axes;
  for (size_t i = 1; i < flange_in_base.size(); ++i) {
    const Eigen::AngleAxisd relative((flange_in_base[0].linear().transpose() * flange_in_base[i].linear()));
    if (relative.angle() >= min_rotation_rad) axes.push_back(relative.axis());
  }
  bool two_axes = false;
  for (size_t i = 0; i < axes.size() && !two_axes; ++i) {
    for (size_t j = i + 1; j < axes.size() && !two_axes; ++j) {
      two_axes = axes[i].cross(axes[j]).norm() > std::sin(0.17);
    }
  }
  if (!two_axes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "degenerate motions: the flange must turn by at least %.1f deg about at least two different axes between "
        "the poses (%d of %d poses turned enough)",
        min_rotation_rad * 180.0 / M_PI, axes.size(), flange_in_base.size() - 1));
  }
  // Eye-to-hand with OpenCV's eye-in-hand solver: pass base-in-flange as "gripper to base"; the result is then
  // the camera in the base.
  std::vector<cv::Mat> r_base_in_flange, t_base_in_flange, r_board_in_camera, t_board_in_camera;
  for (size_t i = 0; i < flange_in_base.size(); ++i) {
    const Eigen::Isometry3d base_in_flange = flange_in_base[i].inverse();
    cv::Mat r, t;
    cv::eigen2cv(Eigen::Matrix3d(base_in_flange.linear()), r);
    cv::eigen2cv(Eigen::Vector3d(base_in_flange.translation()), t);
    r_base_in_flange.push_back(r);
    t_base_in_flange.push_back(t);
    cv::Mat rc, tc;
    cv::eigen2cv(Eigen::Matrix3d(board_in_camera[i].linear()), rc);
    cv::eigen2cv(Eigen::Vector3d(board_in_camera[i].translation()), tc);
    r_board_in_camera.push_back(rc);
    t_board_in_camera.push_back(tc);
  }
  cv::Mat r_out, t_out;
  try {
    cv::calibrateHandEye(r_base_in_flange, t_base_in_flange, r_board_in_camera, t_board_in_camera, r_out, t_out,
                         cv::CALIB_HAND_EYE_PARK);
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("calibrateHandEye: ", e.what()));
  }
  HandEyeResult result;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(r_out, r);
  cv::cv2eigen(t_out, t);
  result.camera_in_base.linear() = r;
  result.camera_in_base.translation() = t;
  // The board on the flange: averaged over the poses, then each pose's disagreement.
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  Eigen::Quaterniond first;
  Eigen::Vector4d quaternion_sum = Eigen::Vector4d::Zero();
  std::vector<Eigen::Isometry3d> boards;
  for (size_t i = 0; i < flange_in_base.size(); ++i) {
    const Eigen::Isometry3d board = flange_in_base[i].inverse() * result.camera_in_base * board_in_camera[i];
    boards.push_back(board);
    translation_sum += board.translation();
    Eigen::Quaterniond q(board.linear());
    if (i == 0) first = q;
    if (q.dot(first) < 0) q.coeffs() *= -1.0;
    quaternion_sum += q.coeffs();
  }
  result.board_in_flange.translation() = translation_sum / boards.size();
  result.board_in_flange.linear() = Eigen::Quaterniond(quaternion_sum.normalized()).toRotationMatrix();
  for (const Eigen::Isometry3d& board : boards) {
    result.max_translation_residual_m =
        std::max(result.max_translation_residual_m, (board.translation() - result.board_in_flange.translation()).norm());
    result.max_rotation_residual_rad = std::max(
        result.max_rotation_residual_rad, RotationAngle(result.board_in_flange.linear().transpose() * board.linear()));
  }
  return result;
}

std::string CameraBlockYaml(const Eigen::Isometry3d& camera_in_world, const PinholeIntrinsics& intrinsics,
                            double depth_min_m, double depth_max_m, const std::string& comment) {
  const Eigen::Quaterniond q(camera_in_world.linear());
  const Eigen::Vector3d p = camera_in_world.translation();
  const cv::Mat& k = intrinsics.camera_matrix;
  std::string out = "camera:\n";
  if (!comment.empty()) absl::StrAppend(&out, "  # ", comment, "\n");
  if (!intrinsics.distortion.empty()) {
    absl::StrAppend(&out, "  # distortion (k1 k2 p1 p2 k3, not applied by the gateway):");
    for (int i = 0; i < intrinsics.distortion.cols; ++i) {
      absl::StrAppend(&out, absl::StrFormat(" %.6g", intrinsics.distortion.at<double>(0, i)));
    }
    absl::StrAppend(&out, "\n");
  }
  absl::StrAppend(&out, absl::StrFormat("  position_m: [%.6f, %.6f, %.6f]\n", p.x(), p.y(), p.z()));
  absl::StrAppend(&out, absl::StrFormat("  quaternion_wxyz: [%.9f, %.9f, %.9f, %.9f]\n", q.w(), q.x(), q.y(), q.z()));
  absl::StrAppend(&out, absl::StrFormat("  width_px: %d\n  height_px: %d\n", intrinsics.image_size.width,
                                        intrinsics.image_size.height));
  absl::StrAppend(&out, absl::StrFormat("  fx_px: %.4f\n  fy_px: %.4f\n  cx_px: %.4f\n  cy_px: %.4f\n",
                                        k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2)));
  absl::StrAppend(&out, absl::StrFormat("  depth_range_m: [%g, %g]\n", depth_min_m, depth_max_m));
  return out;
}

}  // namespace exs2d::calibrate
