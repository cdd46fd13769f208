// The image pre-processing the detector and segmenter contracts share: a heightmap-grid image is zero-padded
// at the bottom and right to a square of side max(rows, cols) and resized to size x size (bilinear), then
// normalised per channel into an NCHW FP32 tensor. Also maps boxes between the grid and the model input.
//
// Thread-safety: immutable value.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_SQUARE_LETTERBOX_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_SQUARE_LETTERBOX_H_

#include <array>
#include <string>

#include <opencv2/core.hpp>

#include "services/grounding/backends/model/tensor.h"

namespace exs2d::grounding {

class SquareLetterbox {
 public:
  SquareLetterbox(cv::Size grid, int size);

  // `rgb`: CV_8UC3 grid-sized. value = (x * scale - mean) / std per channel.
  Tensor ToTensor(const cv::Mat& rgb, const std::string& name, float scale, const std::array<float, 3>& mean,
                  const std::array<float, 3>& std) const;
  // Model-input pixels per grid pixel.
  double scale() const { return scale_; }
  int side() const { return side_; }
  int size() const { return size_; }
  // A size x size single-channel CV_32F map back onto the grid (bilinear), e.g. mask logits.
  cv::Mat ToGrid(const cv::Mat& model_map) const;

 private:
  cv::Size grid_;
  int size_;
  int side_;
  double scale_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_SQUARE_LETTERBOX_H_
