// Binary-mask helpers on the heightmap grid. Masks are CV_8UC1 with 0 = outside and 255 = inside; boxes are
// cv::Rect in heightmap pixels (x = column, y = row). Pure functions; thread-safe.
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_MASKS_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_MASKS_H_

#include <opencv2/core.hpp>

namespace exs2d::grounding {

struct InteriorPoint {
  cv::Point pixel{-1, -1};     // (col, row); (-1, -1) for an empty mask.
  double distance_px = 0.0;    // Euclidean distance to the nearest outside pixel.
};

// The pixel of `mask` farthest from its boundary (max of the distance transform; the grid border counts as
// outside). Ties resolve to the one nearest the mask centroid, so symmetric shapes pick their centre.
InteriorPoint MostInteriorPoint(const cv::Mat& mask);

// A mask of `size` that is 255 inside `box` (clipped to the grid).
cv::Mat BoxMask(cv::Size size, const cv::Rect& box);

// Square box of side 2 * half_size_px + 1 centred on `center`, clipped to the grid.
cv::Rect SquareAround(cv::Point center, int half_size_px, cv::Size size);

// Tight bounding box of the non-zero pixels (empty rect for an empty mask).
cv::Rect MaskBoundingBox(const cv::Mat& mask);

// The largest 8-connected component of `mask` (empty mask in, empty mask out).
cv::Mat LargestComponent(const cv::Mat& mask);

// `mask` with its interior holes filled.
cv::Mat FillHoles(const cv::Mat& mask);

// Intersection over union of two same-sized masks; 0 when both are empty.
double MaskIou(const cv::Mat& a, const cv::Mat& b);

// The square of side `side_m` (grid pixels of `pixel_m`) centred on the bounding box of `mask`, as a mask of
// the same size: the kFixed mask mode's window around a detection.
cv::Mat FixedSquareAround(const cv::Mat& mask, double side_m, double pixel_m);

// Median of the CV_32F `values` over the (2 radius + 1)^2 window around `p`, on the cells where `mask` is
// non-zero (every cell when `mask` is empty); the value at `p` when no cell qualifies.
float MedianAround(const cv::Mat& values, const cv::Mat& mask, cv::Point p, int radius);

// Downsamples a CV_32F map by an integer factor with max pooling (affordance maps for visualisation).
cv::Mat MaxPoolDownsample(const cv::Mat& map, int factor);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_MASKS_H_
