#include "services/grounding/perception/masks.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace exs2d::grounding {
namespace {

TEST(MasksTest, MostInteriorPointOfASquareIsItsCentre) {
  cv::Mat mask(50, 50, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 20, 11, 11)).setTo(255);
  const InteriorPoint p = MostInteriorPoint(mask);
  EXPECT_EQ(p.pixel, cv::Point(15, 25));
  EXPECT_NEAR(p.distance_px, 6.0, 0.5);
}

TEST(MasksTest, MostInteriorPointOfAnLIsOnItsThickestPart) {
  cv::Mat mask(60, 60, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 10, 8, 40)).setTo(255);   // Thin vertical arm.
  mask(cv::Rect(10, 40, 40, 14)).setTo(255);  // Thick foot.
  const InteriorPoint p = MostInteriorPoint(mask);
  EXPECT_GE(p.pixel.y, 40);
  EXPECT_TRUE(mask.at<uint8_t>(p.pixel));
}

TEST(MasksTest, EmptyMaskHasNoInteriorPoint) {
  EXPECT_EQ(MostInteriorPoint(cv::Mat(5, 5, CV_8UC1, cv::Scalar(0))).pixel, cv::Point(-1, -1));
}

TEST(MasksTest, FillHolesClosesARing) {
  cv::Mat ring(30, 30, CV_8UC1, cv::Scalar(0));
  cv::circle(ring, {15, 15}, 10, cv::Scalar(255), 2);
  const cv::Mat filled = FillHoles(ring);
  EXPECT_EQ(filled.at<uint8_t>(15, 15), 255);
  EXPECT_EQ(filled.at<uint8_t>(0, 0), 0);
}

TEST(MasksTest, LargestComponentAndIou) {
  cv::Mat mask(20, 20, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 3, 3)).setTo(255);
  mask(cv::Rect(10, 10, 5, 5)).setTo(255);
  const cv::Mat largest = LargestComponent(mask);
  EXPECT_EQ(cv::countNonZero(largest), 25);
  EXPECT_DOUBLE_EQ(MaskIou(largest, mask), 25.0 / 34.0);
  EXPECT_EQ(MaskBoundingBox(largest), cv::Rect(10, 10, 5, 5));
}

TEST(MasksTest, MaxPoolKeepsPeaks) {
  cv::Mat map(8, 8, CV_32FC1, cv::Scalar(0));
  map.at<float>(5, 6) = 3.0f;
  const cv::Mat pooled = MaxPoolDownsample(map, 4);
  ASSERT_EQ(pooled.size(), cv::Size(2, 2));
  EXPECT_FLOAT_EQ(pooled.at<float>(1, 1), 3.0f);
  EXPECT_FLOAT_EQ(pooled.at<float>(0, 0), 0.0f);
}

}  // namespace
}  // namespace exs2d::grounding
