// A ChArUco calibration board (OpenCV's aruco module, Debian libopencv-contrib-dev): detection of its corners in
// an image, the corners' positions on the board, and rendering of synthetic views at a known pose (the tests'
// ground truth, and a way to check a setup without a camera).
//
// Board frame (OpenCV 4.6's): origin at the board's top-left outer corner as drawn, x to the right along the
// columns, y down along the rows, z into the board (away from a camera that sees the printed side). Meters.
//
// Thread-safety: immutable after Create; methods are const and thread-safe.
// Status codes: Create: INVALID_ARGUMENT naming the field (sizes, marker not smaller than the square, unknown
// dictionary). Detect: NOT_FOUND "board not found" when fewer than `min_corners` corners are seen. Render:
// INVALID_ARGUMENT for a pose with the board behind the camera.
#ifndef EXS2D_TOOLS_CALIBRATE_CHARUCO_BOARD_H_
#define EXS2D_TOOLS_CALIBRATE_CHARUCO_BOARD_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"

namespace exs2d::calibrate {

struct CharucoBoardSpec {
  int squares_x = 7;
  int squares_y = 5;
  double square_m = 0.04;
  double marker_m = 0.03;
  std::string dictionary = "DICT_5X5_100";  // An OpenCV predefined dictionary name.
};

// Corners seen in one image: pixel positions and the corner ids (index into the board's chessboard corners).
struct BoardObservation {
  std::vector<cv::Point2f> corners_px;
  std::vector<int> ids;
};

struct PinholeIntrinsics {
  cv::Mat camera_matrix;  // 3x3 CV_64F.
  cv::Mat distortion;     // 1x5 CV_64F (k1 k2 p1 p2 k3); zeros for an ideal camera.
  cv::Size image_size;
};

class CharucoBoard final {
 public:
  static absl::StatusOr<CharucoBoard> Create(const CharucoBoardSpec& spec);

  const CharucoBoardSpec& spec() const { return spec_; }
  const cv::Ptr<cv::aruco::CharucoBoard>& board() const { return board_; }
  int corner_count() const { return static_cast<int>(board_->chessboardCorners.size()); }
  // Board-frame position of chessboard corner `id` (z = 0).
  Eigen::Vector3d CornerOnBoard(int id) const;

  absl::StatusOr<BoardObservation> Detect(const cv::Mat& image, int min_corners = 6) const;

  // A grey image of the board seen by an ideal pinhole camera at `board_in_camera` (supersampled, then area
  // averaged), white background.
  absl::StatusOr<cv::Mat> Render(const cv::Mat& camera_matrix, cv::Size image_size,
                                 const Eigen::Isometry3d& board_in_camera) const;

 private:
  CharucoBoard(CharucoBoardSpec spec, cv::Ptr<cv::aruco::CharucoBoard> board)
      : spec_(std::move(spec)), board_(std::move(board)) {}

  CharucoBoardSpec spec_;
  cv::Ptr<cv::aruco::CharucoBoard> board_;
};

}  // namespace exs2d::calibrate

#endif  // EXS2D_TOOLS_CALIBRATE_CHARUCO_BOARD_H_
