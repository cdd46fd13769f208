#include "tools/calibrate/charuco_board.h"

#include <map>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace exs2d::calibrate {
namespace {

absl::StatusOr<int> DictionaryId(const std::string& name) {
  static const std::map<std::string, int> kNames = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},     {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},   {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},   {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},     {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},   {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
  };
  const auto found = kNames.find(name);
  if (found == kNames.end()) {
    return absl::InvalidArgumentError(absl::StrCat("board.dictionary: unknown dictionary '", name, "'"));
  }
  return found->second;
}

}  // namespace

absl::StatusOr<CharucoBoard> CharucoBoard::Create(const CharucoBoardSpec& spec) {
  if (spec.squares_x < 3 || spec.squares_y < 3) {
    return absl::InvalidArgumentError("board.squares: at least 3 x 3 squares");
  }
  if (!(spec.square_m > 0.0) || !(spec.marker_m > 0.0) || spec.marker_m >= spec.square_m) {
    return absl::InvalidArgumentError("board.marker_m: must be > 0 and smaller than board.square_m");
  }
  absl::StatusOr<int> dictionary = DictionaryId(spec.dictionary);
  if (!dictionary.ok()) return dictionary.status();
  try {
    cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(
        spec.squares_x, spec.squares_y, static_cast<float>(spec.square_m), static_cast<float>(spec.marker_m),
        cv::aruco::getPredefinedDictionary(*dictionary));
    if (static_cast<int>(board->ids.size()) > board->dictionary->bytesList.rows) {
      return absl::InvalidArgumentError(absl::StrCat("board.dictionary: ", spec.dictionary, " has too few markers for ",
                                                     board->ids.size()));
    }
    return CharucoBoard(spec, board);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("board: ", e.what()));
  }
}

Eigen::Vector3d CharucoBoard::CornerOnBoard(int id) const {
  const cv::Point3f& p = board_->chessboardCorners[id];
  return Eigen::Vector3d(p.x, p.y, p.z);
}

absl::StatusOr<BoardObservation> CharucoBoard::Detect(const cv::Mat& image, int min_corners) const {
  BoardObservation observation;
  try {
    cv::Mat grey = image;
    if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
    parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    cv::aruco::detectMarkers(grey, board_->dictionary, marker_corners, marker_ids, parameters);
    if (!marker_ids.empty()) {
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, board_, observation.corners_px,
                                           observation.ids);
    }
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("board detection: ", e.what()));
  }
  // A corner refined onto the wrong image corner (it happens on steep views) is an outlier of the board's
  // homography: drop corners more than 3 px from it (lens distortion moves corners far less over a board).
  if (observation.ids.size() >= 6) {
    std::vector<cv::Point2f> on_board;
    for (int id : observation.ids) {
      on_board.emplace_back(board_->chessboardCorners[id].x, board_->chessboardCorners[id].y);
    }
    std::vector<unsigned char> inliers;
    try {
      cv::findHomography(on_board, observation.corners_px, cv::RANSAC, 3.0, inliers);
    } catch (const cv::Exception& e) {
      inliers.clear();
    }
    if (inliers.size() == observation.ids.size()) {
      BoardObservation kept;
      for (size_t i = 0; i < inliers.size(); ++i) {
        if (!inliers[i]) continue;
        kept.corners_px.push_back(observation.corners_px[i]);
        kept.ids.push_back(observation.ids[i]);
      }
      observation = std::move(kept);
    }
  }
  if (static_cast<int>(observation.ids.size()) < min_corners) {
    return absl::NotFoundError(absl::StrCat("board not found: ", observation.ids.size(), " of ", corner_count(),
                                            " ChArUco corners seen (need ", min_corners, ")"));
  }
  return observation;
}

absl::StatusOr<cv::Mat> CharucoBoard::Render(const cv::Mat& camera_matrix, cv::Size image_size,
                                             const Eigen::Isometry3d& board_in_camera) const {
  constexpr int kSupersample = 3;
  constexpr int kSquarePx = 120;  // Texture resolution.
  const double px_per_m = kSquarePx / spec_.square_m;
  cv::Mat texture;
  board_->draw(cv::Size(spec_.squares_x * kSquarePx, spec_.squares_y * kSquarePx), texture, 0, 1);
  // Texture pixel (i, j) has its centre at board point ((i + 0.5) / px_per_m, (j + 0.5) / px_per_m, 0): OpenCV
  // 4.6 draws the board with its corners at (x, y) * px_per_m (checked by detecting the flat texture).
  const Eigen::Matrix3d rotation = board_in_camera.linear();
  const Eigen::Vector3d t = board_in_camera.translation();
  Eigen::Matrix3d rt;
  rt.col(0) = rotation.col(0);
  rt.col(1) = rotation.col(1);
  rt.col(2) = t;
  Eigen::Matrix3d texture_to_board;
  texture_to_board << 1.0 / px_per_m, 0.0, 0.5 / px_per_m, 0.0, 1.0 / px_per_m, 0.5 / px_per_m, 0.0, 0.0, 1.0;
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k(r, c) = camera_matrix.at<double>(r, c);
  // Supersampled image: pixel centres at (s * u + (s - 1) / 2) for image pixel u.
  Eigen::Matrix3d to_super;
  to_super << kSupersample, 0.0, (kSupersample - 1) / 2.0, 0.0, kSupersample, (kSupersample - 1) / 2.0, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d h = to_super * k * rt * texture_to_board;
  const Eigen::Vector3d board_centre = board_in_camera * Eigen::Vector3d(spec_.squares_x * spec_.square_m / 2,
                                                                         spec_.squares_y * spec_.square_m / 2, 0);
  if (board_centre.z() <= 0.0) return absl::InvalidArgumentError("render: the board is behind the camera");
  cv::Mat h_cv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) h_cv.at<double>(r, c) = h(r, c);
  cv::Mat super;
  cv::warpPerspective(texture, super, h_cv, cv::Size(image_size.width * kSupersample, image_size.height * kSupersample),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::Mat image;
  cv::resize(super, image, image_size, 0, 0, cv::INTER_AREA);
  return image;
}

}  // namespace exs2d::calibrate
