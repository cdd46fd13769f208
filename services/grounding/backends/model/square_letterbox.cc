#include "services/grounding/backends/model/square_letterbox.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace exs2d::grounding {

SquareLetterbox::SquareLetterbox(cv::Size grid, int size)
    : grid_(grid), size_(size), side_(std::max(grid.width, grid.height)),
      scale_(static_cast<double>(size) / std::max(grid.width, grid.height)) {}

Tensor SquareLetterbox::ToTensor(const cv::Mat& rgb, const std::string& name, float scale,
                                 const std::array<float, 3>& mean, const std::array<float, 3>& std) const {
  cv::Mat square(side_, side_, CV_8UC3, cv::Scalar(0, 0, 0));
  rgb.copyTo(square(cv::Rect(0, 0, rgb.cols, rgb.rows)));
  cv::Mat resized;
  cv::resize(square, resized, cv::Size(size_, size_), 0, 0, cv::INTER_LINEAR);
  Tensor t;
  t.name = name;
  t.shape = {1, 3, size_, size_};
  t.values.resize(static_cast<size_t>(3) * size_ * size_);
  const size_t plane = static_cast<size_t>(size_) * size_;
  for (int r = 0; r < size_; ++r) {
    const cv::Vec3b* row = resized.ptr<cv::Vec3b>(r);
    for (int c = 0; c < size_; ++c) {
      for (int ch = 0; ch < 3; ++ch) {
        t.values[ch * plane + static_cast<size_t>(r) * size_ + c] = (row[c][ch] * scale - mean[ch]) / std[ch];
      }
    }
  }
  return t;
}

cv::Mat SquareLetterbox::ToGrid(const cv::Mat& model_map) const {
  cv::Mat square;
  cv::resize(model_map, square, cv::Size(side_, side_), 0, 0, cv::INTER_LINEAR);
  return square(cv::Rect(0, 0, grid_.width, grid_.height)).clone();
}

}  // namespace exs2d::grounding
