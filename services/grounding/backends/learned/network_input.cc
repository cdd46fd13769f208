#include "services/grounding/backends/learned/network_input.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/model/model_contracts.h"

namespace exs2d::grounding::learned {
namespace {

namespace F = torch::nn::functional;

int PadTo(int n) { return (n + kGridMultiple - 1) / kGridMultiple * kGridMultiple; }

absl::Status CheckMask(const cv::Mat& mask, const cv::Size& size, absl::string_view name) {
  if (mask.empty()) return absl::OkStatus();
  if (mask.type() != CV_8UC1 || mask.size() != size) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": expected a ", size.height, " x ", size.width,
                                                   " CV_8UC1 mask, got ", mask.rows, " x ", mask.cols));
  }
  return absl::OkStatus();
}

torch::Tensor MaskToTensor(const cv::Mat& mask, int rows, int cols) {
  if (mask.empty()) return torch::ones({rows, cols});
  cv::Mat binary;
  cv::Mat nonzero = mask > 0;
  nonzero.convertTo(binary, CV_32F, 1.0 / 255.0);
  return torch::from_blob(binary.data, {rows, cols}, torch::kFloat).clone();
}

// Ravens' normalisation of the colour (channels 0..2, in 0..1) and height (channel 3, meters).
torch::Tensor NormalizeColorHeight(const torch::Tensor& color_height) {
  using namespace exs2d::grounding::contract;
  torch::Tensor color = (color_height.narrow(1, 0, 3) - kRavensColorMean) / kRavensColorStd;
  torch::Tensor height = (color_height.narrow(1, 3, 1) - kRavensDepthMean) / kRavensDepthStd;
  return torch::cat({color, height}, 1);
}

// Samples `source` [B, C, H, W] at continuous (x = col, y = row) pixel coordinates grid_xy [N, h, w, 2]
// (pixel i spans [i, i + 1)), where crop n reads batch element n / group (N = B · group).
torch::Tensor SampleAt(const torch::Tensor& source, torch::Tensor grid_xy, int group) {
  const int64_t height = source.size(2), width = source.size(3);
  torch::Tensor normalized = torch::stack({grid_xy.select(3, 0) * (2.0 / width) - 1.0,
                                           grid_xy.select(3, 1) * (2.0 / height) - 1.0}, 3);
  const auto options =
      F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kZeros).align_corners(false);
  if (group == 1) return F::grid_sample(source, normalized, options);
  // The group's crops stacked along the grid's rows of one batch element, rather than the source repeated
  // `group` times (36 copies of the whole heightmap per pick): every output point is the same bilinear
  // sample of the same source, so the crops are bit for bit the same.
  const int64_t batch = source.size(0), crop_h = grid_xy.size(1), crop_w = grid_xy.size(2);
  torch::Tensor stacked =
      F::grid_sample(source, normalized.reshape({batch, group * crop_h, crop_w, 2}), options);
  return stacked.view({batch, source.size(1), group, crop_h, crop_w})
      .permute({0, 2, 1, 3, 4})
      .reshape({batch * group, source.size(1), crop_h, crop_w});
}

// Crop sampling grid [N, C, C, 2] around centres (row, col) [N, 2] turned by angles [N].
torch::Tensor CropGrid(const torch::Tensor& centers, const torch::Tensor& angles, int crop_px) {
  torch::Tensor offsets = torch::arange(crop_px, torch::kFloat) + 0.5 - crop_px / 2.0;
  torch::Tensor dv = offsets.view({1, crop_px, 1}).expand({1, crop_px, crop_px});  // Along rows (y).
  torch::Tensor du = offsets.view({1, 1, crop_px}).expand({1, crop_px, crop_px});  // Along cols (x).
  torch::Tensor c = torch::cos(angles).view({-1, 1, 1}), s = torch::sin(angles).view({-1, 1, 1});
  // Output offset d shows the source at R(-θ) d: the content appears turned by +θ.
  torch::Tensor x = centers.select(1, 1).view({-1, 1, 1}) + 0.5 + c * du + s * dv;
  torch::Tensor y = centers.select(1, 0).view({-1, 1, 1}) + 0.5 - s * du + c * dv;
  return torch::stack({x, y}, 3);
}

}  // namespace

absl::StatusOr<SceneStack> MakeSceneStack(const Heightmap& heightmap, const cv::Mat& pick_mask,
                                          const cv::Mat& target_mask) {
  const cv::Size size = heightmap.height.size();
  if (heightmap.height.type() != CV_32FC1 || heightmap.color.type() != CV_8UC3 || heightmap.color.size() != size) {
    return absl::InvalidArgumentError("heightmap: expected CV_32FC1 heights and CV_8UC3 colours of one size");
  }
  RETURN_IF_ERROR(CheckMask(pick_mask, size, "pick_mask"));
  RETURN_IF_ERROR(CheckMask(target_mask, size, "target_mask"));
  const int rows = size.height, cols = size.width;
  cv::Mat color;
  heightmap.color.convertTo(color, CV_32FC3, 1.0 / 255.0);
  cv::Mat height = heightmap.height.isContinuous() ? heightmap.height : heightmap.height.clone();
  torch::Tensor stack = torch::zeros({6, PadTo(rows), PadTo(cols)});
  stack.narrow(1, 0, rows).narrow(2, 0, cols).narrow(0, 0, 3).copy_(
      torch::from_blob(color.data, {rows, cols, 3}, torch::kFloat).permute({2, 0, 1}));
  stack[3].narrow(0, 0, rows).narrow(1, 0, cols).copy_(torch::from_blob(height.data, {rows, cols}, torch::kFloat));
  stack[4].narrow(0, 0, rows).narrow(1, 0, cols).copy_(MaskToTensor(pick_mask, rows, cols));
  stack[5].narrow(0, 0, rows).narrow(1, 0, cols).copy_(MaskToTensor(target_mask, rows, cols));
  return SceneStack{stack, rows, cols};
}

torch::Tensor PickInput(const torch::Tensor& full) {
  torch::Tensor half = torch::avg_pool2d(full, 2);
  return torch::cat({NormalizeColorHeight(half.narrow(1, 0, 4)), half.narrow(1, 4, 1)}, 1);
}

torch::Tensor PlaceInput(const torch::Tensor& full, const torch::Tensor& pick_half) {
  torch::Tensor half = torch::avg_pool2d(full, 2);
  const int64_t rows = half.size(2), cols = half.size(3);
  torch::Tensor r = torch::arange(rows, torch::kFloat).view({1, rows, 1});
  torch::Tensor c = torch::arange(cols, torch::kFloat).view({1, 1, cols});
  torch::Tensor dr = r - pick_half.select(1, 0).view({-1, 1, 1});
  torch::Tensor dc = c - pick_half.select(1, 1).view({-1, 1, 1});
  torch::Tensor gaussian = torch::exp(-(dr * dr + dc * dc) / 2.0).unsqueeze(1);
  return torch::cat({NormalizeColorHeight(half.narrow(1, 0, 4)), half.narrow(1, 5, 1), half.narrow(1, 4, 1),
                     gaussian}, 1);
}

torch::Tensor ObjectCrops(const torch::Tensor& full, const torch::Tensor& pick, int crop_px, int rotations) {
  const int64_t batch = full.size(0);
  torch::Tensor angles = (torch::arange(rotations, torch::kFloat) * (2.0 * M_PI / rotations)).repeat({batch});
  torch::Tensor centers = pick.to(torch::kFloat).repeat_interleave(rotations, 0);
  torch::Tensor source = torch::cat({full.narrow(1, 0, 4), full.narrow(1, 4, 1)}, 1);
  torch::Tensor crops = SampleAt(source, CropGrid(centers, angles, crop_px), rotations);
  return torch::cat({NormalizeColorHeight(crops.narrow(1, 0, 4)), crops.narrow(1, 4, 1)}, 1);
}

torch::Tensor TargetCrops(const torch::Tensor& full, const torch::Tensor& place, int crop_px) {
  torch::Tensor angles = torch::zeros({full.size(0)});
  torch::Tensor source = torch::cat({full.narrow(1, 0, 4), full.narrow(1, 5, 1)}, 1);
  torch::Tensor crops = SampleAt(source, CropGrid(place.to(torch::kFloat), angles, crop_px), 1);
  return torch::cat({NormalizeColorHeight(crops.narrow(1, 0, 4)), crops.narrow(1, 4, 1)}, 1);
}

torch::Tensor TransformStack(const torch::Tensor& full, double angle_rad, double d_row, double d_col,
                             std::vector<torch::Tensor*> points) {
  const int64_t height = full.size(2), width = full.size(3);
  const double center_row = height / 2.0, center_col = width / 2.0;
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  // Output pixel p samples the source at centre + R(-α) (p - centre - shift).
  torch::Tensor rows = torch::arange(height, torch::kFloat).view({height, 1}).expand({height, width}) + 0.5;
  torch::Tensor cols = torch::arange(width, torch::kFloat).view({1, width}).expand({height, width}) + 0.5;
  torch::Tensor u = cols - center_col - d_col, v = rows - center_row - d_row;
  torch::Tensor x = center_col + c * u + s * v;
  torch::Tensor y = center_row - s * u + c * v;
  torch::Tensor grid = torch::stack({x, y}, 2).unsqueeze(0).expand({full.size(0), height, width, 2});
  torch::Tensor out = SampleAt(full, grid.contiguous(), 1);
  out.narrow(1, 4, 2).copy_((out.narrow(1, 4, 2) > 0.5).to(torch::kFloat));
  for (torch::Tensor* point : points) {
    // Pixel centre (row + 0.5, col + 0.5) maps to centre + R(α) (s - centre) + shift.
    torch::Tensor pr = point->select(1, 0).to(torch::kFloat) + 0.5 - center_row;
    torch::Tensor pc = point->select(1, 1).to(torch::kFloat) + 0.5 - center_col;
    torch::Tensor new_col = center_col + c * pc - s * pr + d_col - 0.5;
    torch::Tensor new_row = center_row + s * pc + c * pr + d_row - 0.5;
    *point = torch::stack({new_row, new_col}, 1);
  }
  return out;
}

}  // namespace exs2d::grounding::learned
