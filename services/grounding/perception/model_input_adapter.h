// Adapts a cell heightmap to the fixed input of a CLIPort-style model (Ravens: 320 x 160 px at
// 0.003125 m/px over 1.0 m (y) x 0.5 m (x); reference/ravens-cliport-tasks.md §1.1) and maps the model's
// output pixels back to the world.
//
// The model sees a window of model_rows x model_cols pixels of model_pixel_size_m, centred on the cell
// workspace centre (or a configured centre). With the Ravens pixel size the metric scale the model was
// trained at is kept and a smaller workspace is zero-padded (Ravens' value for unseen cells); a different
// pixel size resamples (nearest bin, so heights are never blended across edges). Cells outside the cell
// workspace read as empty.
//
// Input layout (CLIPort `get_image`): HWC float32, channels (R, G, B, h, h, h), colour in 0..255 and heights
// in meters, unnormalised; normalisation belongs to each model's tensor contract.
//
// Thread-safety: immutable after Create.
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_MODEL_INPUT_ADAPTER_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_MODEL_INPUT_ADAPTER_H_

#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "services/grounding/perception/heightmap.h"

namespace exs2d::grounding {

struct ModelInputSpec {
  int rows = 320;  // Along world y.
  int cols = 160;  // Along world x.
  double pixel_size_m = kRavensPixelSizeM;
  // World xy the model window is centred on; the cell workspace centre when unset.
  std::optional<Eigen::Vector2d> center_xy_m;
};

class ModelInputAdapter {
 public:
  // INVALID_ARGUMENT for non-positive sizes or pixel size.
  static absl::StatusOr<ModelInputAdapter> Create(const HeightmapGeometry& cell, const ModelInputSpec& spec = {});

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  // The model window as a heightmap geometry (its bounds in the world).
  const HeightmapGeometry& model_geometry() const { return model_geometry_; }

  // rows x cols CV_32FC(6) as described above. INVALID_ARGUMENT if the heightmap's grid is not the one this
  // adapter was made for.
  absl::StatusOr<cv::Mat> ToModelInput(const Heightmap& heightmap) const;
  // Resamples a single-channel cell image (e.g. a CV_8U mask or CV_32F map) into the model window with
  // nearest-bin sampling; outside cells get 0. INVALID_ARGUMENT on a size mismatch.
  absl::StatusOr<cv::Mat> CellToModel(const cv::Mat& cell_image) const;
  // Resamples a single-channel model-window image back onto the cell grid (nearest bin).
  absl::StatusOr<cv::Mat> ModelToCell(const cv::Mat& model_image) const;
  // Ravens pix_to_xyz in the model window; `height_m` is read by the caller from the model input.
  Eigen::Vector3d ModelPixelToWorld(int row, int col, double height_m) const;

 private:
  ModelInputAdapter(HeightmapGeometry cell, HeightmapGeometry model, cv::Mat model_to_cell_row,
                    cv::Mat model_to_cell_col)
      : cell_geometry_(cell), model_geometry_(model), rows_(model.rows()), cols_(model.cols()),
        model_to_cell_row_(std::move(model_to_cell_row)), model_to_cell_col_(std::move(model_to_cell_col)) {}

  HeightmapGeometry cell_geometry_;
  HeightmapGeometry model_geometry_;
  int rows_;
  int cols_;
  cv::Mat model_to_cell_row_;  // CV_32S rows x 1: cell row for each model row, -1 when outside.
  cv::Mat model_to_cell_col_;  // CV_32S 1 x cols: cell column for each model column, -1 when outside.
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_MODEL_INPUT_ADAPTER_H_
