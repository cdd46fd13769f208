// exs2d_calibrate's computations on synthetic ChArUco views rendered at known poses (CharucoBoard::Render, an
// ideal pinhole camera): intrinsics, camera -> cell extrinsics from a board on the table, and eye-to-hand
// calibration with the board on the flange, each recovered within 2 mm / 0.2 deg; and the clear errors.
#include "tools/calibrate/camera_calibration.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::calibrate {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;
const cv::Size kImage(640, 480);

cv::Mat IdealK() { return (cv::Mat_<double>(3, 3) << 450.0, 0.0, 320.0, 0.0, 450.0, 240.0, 0.0, 0.0, 1.0); }

PinholeIntrinsics Ideal() { return PinholeIntrinsics{IdealK(), cv::Mat::zeros(1, 5, CV_64F), kImage}; }

Eigen::Isometry3d Pose(double x, double y, double z, double rx_deg, double ry_deg, double rz_deg) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  pose.linear() = (Eigen::AngleAxisd(rz_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(ry_deg * kDeg, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(rx_deg * kDeg, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  return pose;
}

// A board facing the camera (its z along the camera's: the printed side towards it), centred at (x, y, z).
Eigen::Isometry3d Facing(const CharucoBoardSpec& spec, double x, double y, double z, double tilt_x_deg,
                         double tilt_y_deg, double spin_deg) {
  const Eigen::Isometry3d centre_to_origin =
      Pose(-spec.squares_x * spec.square_m / 2, -spec.squares_y * spec.square_m / 2, 0, 0, 0, 0);
  return Pose(x, y, z, tilt_x_deg, tilt_y_deg, spin_deg) * centre_to_origin;
}

void ExpectPoseNear(const Eigen::Isometry3d& actual, const Eigen::Isometry3d& expected, double max_m,
                    double max_rad) {
  std::printf("recovered within %.3f mm / %.4f deg\n", 1e3 * (actual.translation() - expected.translation()).norm(),
              Eigen::AngleAxisd(actual.linear().transpose() * expected.linear()).angle() / kDeg);
  EXPECT_LT((actual.translation() - expected.translation()).norm(), max_m)
      << "got " << actual.translation().transpose() << " expected " << expected.translation().transpose();
  EXPECT_LT(Eigen::AngleAxisd(actual.linear().transpose() * expected.linear()).angle(), max_rad);
}

TEST(CameraCalibrationTest, RenderedBoardIsDetectedAtItsPose) {
  absl::StatusOr<CharucoBoard> board = CharucoBoard::Create({});
  ASSERT_TRUE(board.ok()) << board.status();
  const Eigen::Isometry3d truth = Facing(board->spec(), 0.01, -0.02, 0.5, 15, -10, 20);
  absl::StatusOr<cv::Mat> image = board->Render(IdealK(), kImage, truth);
  ASSERT_TRUE(image.ok());
  absl::StatusOr<BoardObservation> seen = board->Detect(*image);
  ASSERT_TRUE(seen.ok()) << seen.status();
  EXPECT_EQ(static_cast<int>(seen->ids.size()), board->corner_count());
  absl::StatusOr<BoardPose> pose = EstimateBoardPose(*board, *seen, Ideal());
  ASSERT_TRUE(pose.ok()) << pose.status();
  ExpectPoseNear(pose->board_in_camera, truth, 0.002, 0.2 * kDeg);
  EXPECT_LT(pose->rms_reprojection_px, 0.3);
}

TEST(CameraCalibrationTest, IntrinsicsFromViewsAtDifferentAngles) {
  absl::StatusOr<CharucoBoard> board = CharucoBoard::Create({});
  ASSERT_TRUE(board.ok());
  std::vector<BoardObservation> views;
  const double tilts[][3] = {{0, 0, 0}, {25, 0, 10}, {-25, 5, -10}, {0, 25, 30}, {5, -25, -20}, {20, 20, 5},
                             {-20, -15, 15}, {10, -10, 40}};
  for (const auto& tilt : tilts) {
    absl::StatusOr<cv::Mat> image =
        board->Render(IdealK(), kImage, Facing(board->spec(), 0.02 * tilt[2] / 40, 0.0, 0.45, tilt[0], tilt[1], tilt[2]));
    ASSERT_TRUE(image.ok());
    absl::StatusOr<BoardObservation> seen = board->Detect(*image);
    ASSERT_TRUE(seen.ok()) << seen.status();
    views.push_back(*seen);
  }
  absl::StatusOr<IntrinsicsResult> result = CalibrateIntrinsics(*board, views, kImage);
  ASSERT_TRUE(result.ok()) << result.status();
  const cv::Mat& k = result->intrinsics.camera_matrix;
  EXPECT_NEAR(k.at<double>(0, 0), 450.0, 4.5);
  EXPECT_NEAR(k.at<double>(1, 1), 450.0, 4.5);
  EXPECT_NEAR(k.at<double>(0, 2), 320.0, 4.0);
  EXPECT_NEAR(k.at<double>(1, 2), 240.0, 4.0);
  EXPECT_LT(result->rms_reprojection_px, 0.5);
}

// The lab cell's camera, 0.9 m above the table looking down; a 56 x 40 cm board lying on the table at a
// measured pose.
TEST(CameraCalibrationTest, CameraInCellFromABoardAtAKnownPoseOnTheTable) {
  CharucoBoardSpec spec;
  spec.square_m = 0.08;
  spec.marker_m = 0.06;
  absl::StatusOr<CharucoBoard> board = CharucoBoard::Create(spec);
  ASSERT_TRUE(board.ok());
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();
  camera_in_world.translation() = Eigen::Vector3d(0.315, 0.0, 0.90);
  camera_in_world.linear() = Eigen::Quaterniond(0.0, 0.7071067811865476, -0.7071067811865476, 0.0).toRotationMatrix();
  // Printed side up (board z into the board = world -z), origin at (0.05, -0.18), turned 5 deg.
  const Eigen::Isometry3d board_in_world = Pose(0.05, -0.18, 0.0, 180, 0, 5);
  const Eigen::Isometry3d board_in_camera = camera_in_world.inverse() * board_in_world;
  absl::StatusOr<cv::Mat> image = board->Render(IdealK(), kImage, board_in_camera);
  ASSERT_TRUE(image.ok());
  absl::StatusOr<BoardObservation> seen = board->Detect(*image);
  ASSERT_TRUE(seen.ok()) << seen.status();
  absl::StatusOr<BoardPose> pose = EstimateBoardPose(*board, *seen, Ideal());
  ASSERT_TRUE(pose.ok()) << pose.status();
  ExpectPoseNear(CameraInWorldFromBoard(board_in_world, pose->board_in_camera), camera_in_world, 0.002, 0.2 * kDeg);
}

// Eye to hand: the camera fixed over the cell, a board on the flange, the arm moved through N poses.
TEST(CameraCalibrationTest, HandEyeRecoversTheCameraInTheArmBase) {
  CharucoBoardSpec spec;
  spec.squares_x = 5;
  spec.squares_y = 4;
  spec.square_m = 0.05;
  spec.marker_m = 0.038;
  absl::StatusOr<CharucoBoard> board = CharucoBoard::Create(spec);
  ASSERT_TRUE(board.ok());
  Eigen::Isometry3d camera_in_base = Eigen::Isometry3d::Identity();
  camera_in_base.translation() = Eigen::Vector3d(0.315, -0.25, 0.90);
  camera_in_base.linear() = Eigen::Quaterniond(0.0, 0.7071067811865476, -0.7071067811865476, 0.0).toRotationMatrix();
  // The board lies across the flange, its z along the flange's (tool down: printed side up at the camera).
  const Eigen::Isometry3d board_in_flange = Pose(-0.125, -0.10, 0.01, 0, 0, 0);
  const double flange_poses[][6] = {{0.30, -0.25, 0.35, 180, 0, 0},   {0.32, -0.20, 0.40, 165, 10, 20},
                                    {0.28, -0.30, 0.30, 195, -10, -30}, {0.35, -0.25, 0.38, 175, 15, 60},
                                    {0.25, -0.22, 0.33, 185, -15, -60}, {0.30, -0.28, 0.42, 170, -5, 90}};
  std::vector<Eigen::Isometry3d> flanges, seen_boards;
  for (const auto& f : flange_poses) {
    const Eigen::Isometry3d flange = Pose(f[0], f[1], f[2], f[3], f[4], f[5]);
    const Eigen::Isometry3d truth = camera_in_base.inverse() * flange * board_in_flange;
    absl::StatusOr<cv::Mat> image = board->Render(IdealK(), kImage, truth);
    ASSERT_TRUE(image.ok()) << image.status();
    absl::StatusOr<BoardObservation> seen = board->Detect(*image);
    ASSERT_TRUE(seen.ok()) << seen.status();
    absl::StatusOr<BoardPose> pose = EstimateBoardPose(*board, *seen, Ideal());
    ASSERT_TRUE(pose.ok()) << pose.status();
    flanges.push_back(flange);
    seen_boards.push_back(pose->board_in_camera);
  }
  absl::StatusOr<HandEyeResult> result = HandEyeCameraInBase(flanges, seen_boards);
  ASSERT_TRUE(result.ok()) << result.status();
  ExpectPoseNear(result->camera_in_base, camera_in_base, 0.002, 0.2 * kDeg);
  ExpectPoseNear(result->board_in_flange, board_in_flange, 0.002, 0.2 * kDeg);
  EXPECT_LT(result->max_translation_residual_m, 0.003);
}

TEST(CameraCalibrationTest, ClearErrorsForTooFewViewsNoBoardAndDegenerateMotions) {
  absl::StatusOr<CharucoBoard> board = CharucoBoard::Create({});
  ASSERT_TRUE(board.ok());
  absl::StatusOr<IntrinsicsResult> few = CalibrateIntrinsics(*board, std::vector<BoardObservation>(2), kImage);
  EXPECT_EQ(few.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(few.status().message(), HasSubstr("too few views"));

  absl::StatusOr<BoardObservation> blank = board->Detect(cv::Mat(kImage, CV_8UC1, cv::Scalar(255)));
  EXPECT_EQ(blank.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(blank.status().message(), HasSubstr("board not found"));

  // Pure translations, then rotations about one axis only.
  std::vector<Eigen::Isometry3d> flanges = {Pose(0.3, 0, 0.3, 180, 0, 0), Pose(0.35, 0, 0.3, 180, 0, 0),
                                            Pose(0.3, 0.05, 0.35, 180, 0, 0)};
  std::vector<Eigen::Isometry3d> boards(3, Pose(0, 0, 0.6, 0, 0, 0));
  absl::StatusOr<HandEyeResult> translated = HandEyeCameraInBase(flanges, boards);
  EXPECT_EQ(translated.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(translated.status().message(), HasSubstr("degenerate motions"));
  flanges = {Pose(0.3, 0, 0.3, 180, 0, 0), Pose(0.3, 0, 0.3, 180, 0, 30), Pose(0.3, 0, 0.3, 180, 0, 60)};
  EXPECT_EQ(HandEyeCameraInBase(flanges, boards).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(HandEyeCameraInBase(std::vector<Eigen::Isometry3d>(2), std::vector<Eigen::Isometry3d>(2)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(CharucoBoard::Create({7, 5, 0.04, 0.05, "DICT_5X5_100"}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::calibrate
