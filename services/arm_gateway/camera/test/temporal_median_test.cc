#include "services/arm_gateway/camera/temporal_median.h"

#include "gtest/gtest.h"

namespace exs2d::arm_gateway::camera {
namespace {

cv::Mat Pixel(uint16_t value) { return cv::Mat(1, 1, CV_16UC1, cv::Scalar(value)); }

TEST(TemporalMedianTest, MedianOfValidSamplesPerPixel) {
  cv::Mat a(1, 2, CV_16UC1), b(1, 2, CV_16UC1), c(1, 2, CV_16UC1);
  a.at<uint16_t>(0, 0) = 900;  b.at<uint16_t>(0, 0) = 1000; c.at<uint16_t>(0, 0) = 5000;  // Outlier rejected.
  a.at<uint16_t>(0, 1) = 700;  b.at<uint16_t>(0, 1) = 0;    c.at<uint16_t>(0, 1) = 710;   // One dropout.
  absl::StatusOr<cv::Mat> median = TemporalMedianDepth({a, b, c});
  ASSERT_TRUE(median.ok()) << median.status();
  EXPECT_EQ(median->at<uint16_t>(0, 0), 1000);
  EXPECT_EQ(median->at<uint16_t>(0, 1), 700) << "even count of valid samples: the lower middle, a measured value";
}

TEST(TemporalMedianTest, PixelValidInFewerThanHalfTheFramesIsInvalid) {
  absl::StatusOr<cv::Mat> median = TemporalMedianDepth({Pixel(800), Pixel(0), Pixel(0)});
  ASSERT_TRUE(median.ok());
  EXPECT_EQ(median->at<uint16_t>(0, 0), 0);
}

TEST(TemporalMedianTest, RejectsNoFramesAndMixedFrames) {
  EXPECT_EQ(TemporalMedianDepth({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(TemporalMedianDepth({Pixel(1), cv::Mat(2, 1, CV_16UC1, cv::Scalar(1))}).status().code(),
            absl::StatusCode::kDataLoss);
  EXPECT_EQ(TemporalMedianDepth({Pixel(1), cv::Mat(1, 1, CV_32FC1)}).status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace exs2d::arm_gateway::camera
