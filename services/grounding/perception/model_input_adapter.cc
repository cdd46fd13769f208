#include "services/grounding/perception/model_input_adapter.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::grounding {

absl::StatusOr<ModelInputAdapter> ModelInputAdapter::Create(const HeightmapGeometry& cell,
                                                            const ModelInputSpec& spec) {
  if (spec.rows <= 0 || spec.cols <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("model input size must be positive, got ", spec.cols, "x",
                                                   spec.rows));
  }
  if (!std::isfinite(spec.pixel_size_m) || spec.pixel_size_m <= 0.0) {
    return absl::InvalidArgumentError("model input pixel_size_m must be finite and positive");
  }
  const WorkspaceBounds& cb = cell.bounds();
  Eigen::Vector2d center = spec.center_xy_m.value_or(
      Eigen::Vector2d(0.5 * (cb.x_min_m + cb.x_max_m), 0.5 * (cb.y_min_m + cb.y_max_m)));
  if (!center.allFinite()) return absl::InvalidArgumentError("model input center_xy_m must be finite");
  WorkspaceBounds mb;
  mb.x_min_m = center.x() - 0.5 * spec.cols * spec.pixel_size_m;
  mb.x_max_m = center.x() + 0.5 * spec.cols * spec.pixel_size_m;
  mb.y_min_m = center.y() - 0.5 * spec.rows * spec.pixel_size_m;
  mb.y_max_m = center.y() + 0.5 * spec.rows * spec.pixel_size_m;
  mb.z_min_m = cb.z_min_m;
  mb.z_max_m = cb.z_max_m;
  ASSIGN_OR_RETURN(HeightmapGeometry model, HeightmapGeometry::Create(mb, spec.pixel_size_m));
  cv::Mat row_map(model.rows(), 1, CV_32S);
  cv::Mat col_map(1, model.cols(), CV_32S);
  for (int r = 0; r < model.rows(); ++r) {
    const Eigen::Vector3d p = model.PixelCenterToWorld(r, 0, 0.0);
    const int cell_row = cell.WorldToBin(p.x(), p.y()).y;
    row_map.at<int>(r, 0) = (cell_row >= 0 && cell_row < cell.rows()) ? cell_row : -1;
  }
  for (int c = 0; c < model.cols(); ++c) {
    const Eigen::Vector3d p = model.PixelCenterToWorld(0, c, 0.0);
    const int cell_col = cell.WorldToBin(p.x(), p.y()).x;
    col_map.at<int>(0, c) = (cell_col >= 0 && cell_col < cell.cols()) ? cell_col : -1;
  }
  return ModelInputAdapter(cell, model, std::move(row_map), std::move(col_map));
}

absl::StatusOr<cv::Mat> ModelInputAdapter::ToModelInput(const Heightmap& heightmap) const {
  if (heightmap.height.size() != cell_geometry_.size() || heightmap.color.size() != cell_geometry_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("heightmap is ", heightmap.height.cols, "x", heightmap.height.rows,
                                                   " but the adapter expects ", cell_geometry_.cols(), "x",
                                                   cell_geometry_.rows()));
  }
  cv::Mat input(rows_, cols_, CV_32FC(6), cv::Scalar::all(0.0));
  for (int r = 0; r < rows_; ++r) {
    const int cell_row = model_to_cell_row_.at<int>(r, 0);
    if (cell_row < 0) continue;
    float* out = input.ptr<float>(r);
    const float* h = heightmap.height.ptr<float>(cell_row);
    const cv::Vec3b* rgb = heightmap.color.ptr<cv::Vec3b>(cell_row);
    for (int c = 0; c < cols_; ++c) {
      const int cell_col = model_to_cell_col_.at<int>(0, c);
      if (cell_col < 0) continue;
      float* px = out + 6 * c;
      px[0] = rgb[cell_col][0];
      px[1] = rgb[cell_col][1];
      px[2] = rgb[cell_col][2];
      px[3] = px[4] = px[5] = h[cell_col];
    }
  }
  return input;
}

absl::StatusOr<cv::Mat> ModelInputAdapter::CellToModel(const cv::Mat& cell_image) const {
  if (cell_image.size() != cell_geometry_.size() || cell_image.channels() != 1) {
    return absl::InvalidArgumentError("CellToModel expects a single-channel image of the cell heightmap size");
  }
  cv::Mat out(rows_, cols_, cell_image.type(), cv::Scalar(0));
  const size_t elem = cell_image.elemSize();
  for (int r = 0; r < rows_; ++r) {
    const int cell_row = model_to_cell_row_.at<int>(r, 0);
    if (cell_row < 0) continue;
    for (int c = 0; c < cols_; ++c) {
      const int cell_col = model_to_cell_col_.at<int>(0, c);
      if (cell_col < 0) continue;
      std::memcpy(out.ptr(r, c), cell_image.ptr(cell_row, cell_col), elem);
    }
  }
  return out;
}

absl::StatusOr<cv::Mat> ModelInputAdapter::ModelToCell(const cv::Mat& model_image) const {
  if (model_image.rows != rows_ || model_image.cols != cols_ || model_image.channels() != 1) {
    return absl::InvalidArgumentError("ModelToCell expects a single-channel image of the model input size");
  }
  cv::Mat out(cell_geometry_.size(), model_image.type(), cv::Scalar(0));
  const size_t elem = model_image.elemSize();
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const Eigen::Vector3d p = cell_geometry_.PixelCenterToWorld(r, c, 0.0);
      const cv::Point m = model_geometry_.WorldToBin(p.x(), p.y());
      if (!model_geometry_.Contains(m)) continue;
      std::memcpy(out.ptr(r, c), model_image.ptr(m.y, m.x), elem);
    }
  }
  return out;
}

Eigen::Vector3d ModelInputAdapter::ModelPixelToWorld(int row, int col, double height_m) const {
  return model_geometry_.RavensPixelToWorld(row, col, height_m);
}

}  // namespace exs2d::grounding
