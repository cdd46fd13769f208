#include "services/grounding/perception/masks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace exs2d::grounding {

InteriorPoint MostInteriorPoint(const cv::Mat& mask) {
  InteriorPoint best;
  if (mask.empty() || cv::countNonZero(mask) == 0) return best;
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat distance;
  cv::distanceTransform(padded, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const cv::Moments m = cv::moments(mask, true);
  const double cx = m.m10 / m.m00;
  const double cy = m.m01 / m.m00;
  double best_distance = -1.0;
  double best_offset = std::numeric_limits<double>::infinity();
  for (int r = 0; r < mask.rows; ++r) {
    const float* row = distance.ptr<float>(r + 1) + 1;
    for (int c = 0; c < mask.cols; ++c) {
      const double d = row[c];
      if (d <= 0.0 || d < best_distance - 1e-3) continue;
      const double offset = (c - cx) * (c - cx) + (r - cy) * (r - cy);
      if (d > best_distance + 1e-3 || offset < best_offset) {
        best_distance = std::max(best_distance, d);
        best_offset = offset;
        best.pixel = {c, r};
      }
    }
  }
  best.distance_px = best_distance;
  return best;
}

cv::Mat BoxMask(cv::Size size, const cv::Rect& box) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  const cv::Rect clipped = box & cv::Rect(0, 0, size.width, size.height);
  if (clipped.area() > 0) mask(clipped).setTo(255);
  return mask;
}

cv::Rect SquareAround(cv::Point center, int half_size_px, cv::Size size) {
  const cv::Rect box(center.x - half_size_px, center.y - half_size_px, 2 * half_size_px + 1, 2 * half_size_px + 1);
  return box & cv::Rect(0, 0, size.width, size.height);
}

cv::Rect MaskBoundingBox(const cv::Mat& mask) {
  if (mask.empty() || cv::countNonZero(mask) == 0) return {};
  return cv::boundingRect(mask);
}

cv::Mat LargestComponent(const cv::Mat& mask) {
  cv::Mat out(mask.size(), CV_8UC1, cv::Scalar(0));
  if (mask.empty()) return out;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) best = i, best_area = area;
  }
  if (best > 0) out.setTo(255, labels == best);
  return out;
}

cv::Mat FillHoles(const cv::Mat& mask) {
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat outside = padded.clone();
  cv::floodFill(outside, cv::Point(0, 0), cv::Scalar(255));
  cv::Mat holes;
  cv::bitwise_not(outside, holes);
  cv::Mat filled = padded | holes;
  return filled(cv::Rect(1, 1, mask.cols, mask.rows)).clone();
}

double MaskIou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni == 0 ? 0.0 : static_cast<double>(inter) / uni;
}

cv::Mat MaxPoolDownsample(const cv::Mat& map, int factor) {
  if (factor <= 1) return map.clone();
  const int rows = (map.rows + factor - 1) / factor;
  const int cols = (map.cols + factor - 1) / factor;
  cv::Mat out(rows, cols, CV_32FC1, cv::Scalar(-std::numeric_limits<float>::infinity()));
  for (int r = 0; r < map.rows; ++r) {
    const float* in = map.ptr<float>(r);
    float* o = out.ptr<float>(r / factor);
    for (int c = 0; c < map.cols; ++c) o[c / factor] = std::max(o[c / factor], in[c]);
  }
  return out;
}

cv::Mat FixedSquareAround(const cv::Mat& mask, double side_m, double pixel_m) {
  const cv::Rect box = MaskBoundingBox(mask);
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * side_m / pixel_m)));
  return BoxMask(mask.size(), SquareAround((box.tl() + box.br()) / 2, half, mask.size()));
}

float MedianAround(const cv::Mat& values, const cv::Mat& mask, cv::Point p, int radius) {
  std::vector<float> window;
  for (int r = std::max(0, p.y - radius); r <= std::min(values.rows - 1, p.y + radius); ++r) {
    for (int c = std::max(0, p.x - radius); c <= std::min(values.cols - 1, p.x + radius); ++c) {
      if (mask.empty() || mask.at<uint8_t>(r, c)) window.push_back(values.at<float>(r, c));
    }
  }
  if (window.empty()) return values.at<float>(p.y, p.x);
  std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
  return window[window.size() / 2];
}

}  // namespace exs2d::grounding
