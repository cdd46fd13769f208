// Orthographic heightmap and colormap of one RGB-D observation (Ravens `get_heightmap`,
// reference/ravens-cliport-tasks.md §1.3): every valid depth pixel is back-projected, moved to the world
// frame, kept when inside the workspace bounds, and binned with floor; each cell keeps its highest point
// (height = max over points) and that point's colour.
//
// Missing depth (0, NaN, inf, outside the observation's depth range) produces no point. Cells without a
// point have height 0, colour (0, 0, 0) and valid = 0 (Ravens leaves them 0 too; `valid` lets callers tell
// "table" from "unseen", e.g. occlusion shadows). Points slightly below z_min (sensor noise on the table) are
// kept up to `floor_tolerance_m` below it, with height clamped to 0 — a deliberate deviation from Ravens'
// strict z >= z_min, which otherwise punches holes in the table.
//
// Units: meters. Thread-safety: a pure function of its inputs.
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_HEIGHTMAP_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_HEIGHTMAP_H_

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "services/grounding/perception/heightmap_geometry.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding {

struct Heightmap {
  HeightmapGeometry geometry;
  cv::Mat height;  // CV_32FC1 rows x cols, meters above z_min.
  cv::Mat color;   // CV_8UC3 rows x cols, RGB of the highest point.
  cv::Mat valid;   // CV_8UC1 rows x cols, 255 where at least one point fell.
};

struct HeightmapOptions {
  double floor_tolerance_m = 0.005;
};

// INVALID_ARGUMENT when the observation fails ValidateObservation.
absl::StatusOr<Heightmap> ComputeHeightmap(const Observation& observation, const HeightmapGeometry& geometry,
                                           const HeightmapOptions& options = {});

// The sub-heightmap of `box` (heightmap pixels) with its own geometry (bounds of the crop); pixel data is
// copied. INVALID_ARGUMENT when the box does not lie inside the grid or is empty.
absl::StatusOr<Heightmap> CropHeightmap(const Heightmap& heightmap, const cv::Rect& box);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_HEIGHTMAP_H_
