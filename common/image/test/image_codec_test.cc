#include "common/image/image_codec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <string>

namespace exs2d {
namespace {

using ::testing::HasSubstr;

cv::Mat MakeColor(int width, int height) {
  cv::Mat rgb(height, width, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  return rgb;
}

cv::Mat MakeDepth(int width, int height) {
  cv::Mat depth(height, width, CV_32FC1);
  cv::RNG rng(11);
  rng.fill(depth, cv::RNG::UNIFORM, 0.2, 1.5);
  return depth;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

void ExpectInvalid(const absl::Status& status, absl::string_view fragment) {
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  EXPECT_THAT(std::string(status.message()), HasSubstr(std::string(fragment)));
}

TEST(ImageCodecTest, RawRgbRoundTripIsExactAndRgbOrdered) {
  cv::Mat rgb = MakeColor(32, 24);
  rgb.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 10, 20);  // R, G, B
  absl::StatusOr<EncodedImage> encoded = EncodeColorImage(rgb, ImageEncoding::kRawRgb8);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  EXPECT_EQ(encoded->width, 32);
  EXPECT_EQ(encoded->height, 24);
  ASSERT_EQ(encoded->data.size(), 32u * 24u * 3u);
  EXPECT_EQ(static_cast<unsigned char>(encoded->data[0]), 255);
  EXPECT_EQ(static_cast<unsigned char>(encoded->data[2]), 20);
  absl::StatusOr<cv::Mat> decoded = DecodeColorImage(*encoded);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(MaxAbsDiff(*decoded, rgb), 0.0);
}

TEST(ImageCodecTest, PngColorRoundTripIsExact) {
  const cv::Mat rgb = MakeColor(40, 30);
  absl::StatusOr<EncodedImage> encoded = EncodeColorImage(rgb, ImageEncoding::kPng);
  ASSERT_TRUE(encoded.ok()) << encoded.status();
  absl::StatusOr<cv::Mat> decoded = DecodeColorImage(*encoded);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_EQ(MaxAbsDiff(*decoded, rgb), 0.0);
}

TEST(ImageCodecTest, JpegRoundTripIsCloseAndQualityMatters) {
  cv::Mat rgb(48, 64, CV_8UC3, cv::Scalar(200, 60, 30));  // a flat red: JPEG keeps it nearly exact
  absl::StatusOr<EncodedImage> high = EncodeColorImage(rgb, ImageEncoding::kJpeg, 95);
  absl::StatusOr<EncodedImage> low = EncodeColorImage(MakeColor(64, 48), ImageEncoding::kJpeg, 5);
  absl::StatusOr<EncodedImage> low_high = EncodeColorImage(MakeColor(64, 48), ImageEncoding::kJpeg, 95);
  ASSERT_TRUE(high.ok() && low.ok() && low_high.ok());
  EXPECT_LT(low->data.size(), low_high->data.size());
  absl::StatusOr<cv::Mat> decoded = DecodeColorImage(*high);
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_LE(MaxAbsDiff(*decoded, rgb), 4.0);
  // Channel order survives the BGR detour: red stays the largest channel.
  const cv::Vec3b pixel = decoded->at<cv::Vec3b>(10, 10);
  EXPECT_GT(pixel[0], pixel[2]);
}

TEST(ImageCodecTest, DepthRoundTrips) {
  const cv::Mat depth = MakeDepth(20, 10);
  absl::StatusOr<EncodedImage> f32 = EncodeDepthImage(depth, ImageEncoding::kRawDepthF32);
  absl::StatusOr<EncodedImage> u16 = EncodeDepthImage(depth, ImageEncoding::kRawDepthU16Mm);
  absl::StatusOr<EncodedImage> png = EncodeDepthImage(depth, ImageEncoding::kPng);
  ASSERT_TRUE(f32.ok() && u16.ok() && png.ok());
  EXPECT_EQ(f32->data.size(), 20u * 10u * 4u);
  EXPECT_EQ(u16->data.size(), 20u * 10u * 2u);
  EXPECT_EQ(MaxAbsDiff(*DecodeDepthImage(*f32), depth), 0.0);
  EXPECT_LE(MaxAbsDiff(*DecodeDepthImage(*u16), depth), 0.0005 + 1e-6);
  EXPECT_LE(MaxAbsDiff(*DecodeDepthImage(*png), depth), 0.0005 + 1e-6);
}

TEST(ImageCodecTest, NonFiniteDepthBecomesNoReadingAndNegativeIsRejected) {
  cv::Mat depth = MakeDepth(4, 4);
  depth.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  absl::StatusOr<EncodedImage> u16 = EncodeDepthImage(depth, ImageEncoding::kRawDepthU16Mm);
  ASSERT_TRUE(u16.ok()) << u16.status();
  EXPECT_EQ(DecodeDepthImage(*u16)->at<float>(1, 1), 0.0f);
  depth.at<float>(2, 3) = -0.5f;
  ExpectInvalid(EncodeDepthImage(depth, ImageEncoding::kRawDepthU16Mm).status(), "pixel (3, 2)");
  depth.at<float>(2, 3) = 70.0f;
  ExpectInvalid(EncodeDepthImage(depth, ImageEncoding::kPng).status(), "65.535");
}

TEST(ImageCodecTest, RawSizeMismatchIsRejected) {
  EncodedImage image{4, 4, ImageEncoding::kRawRgb8, std::string(47, '\0')};
  ExpectInvalid(DecodeColorImage(image).status(), "needs 48 bytes, got 47");
  image.encoding = ImageEncoding::kRawDepthF32;
  ExpectInvalid(DecodeDepthImage(image).status(), "needs 64 bytes");
  image.encoding = ImageEncoding::kRawDepthU16Mm;
  image.data.assign(33, '\0');
  ExpectInvalid(DecodeDepthImage(image).status(), "needs 32 bytes");
}

TEST(ImageCodecTest, CorruptCompressedDataIsRejected) {
  absl::StatusOr<EncodedImage> png = EncodeColorImage(MakeColor(16, 16), ImageEncoding::kPng);
  absl::StatusOr<EncodedImage> jpeg = EncodeColorImage(MakeColor(16, 16), ImageEncoding::kJpeg, 80);
  ASSERT_TRUE(png.ok() && jpeg.ok());

  EncodedImage garbage{16, 16, ImageEncoding::kPng, "definitely not a png file at all"};
  ExpectInvalid(DecodeColorImage(garbage).status(), "not a PNG");
  garbage.encoding = ImageEncoding::kJpeg;
  ExpectInvalid(DecodeColorImage(garbage).status(), "not a JPEG");

  EncodedImage truncated = *png;
  truncated.data.resize(truncated.data.size() / 2);
  ExpectInvalid(DecodeColorImage(truncated).status(), "corrupt PNG");

  EncodedImage broken_jpeg = *jpeg;
  broken_jpeg.data.resize(40);
  EXPECT_EQ(DecodeColorImage(broken_jpeg).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ImageCodecTest, DeclaredSizeMustMatchCompressedData) {
  absl::StatusOr<EncodedImage> png = EncodeColorImage(MakeColor(16, 12), ImageEncoding::kPng);
  ASSERT_TRUE(png.ok());
  EncodedImage lying = *png;
  lying.width = 17;
  ExpectInvalid(DecodeColorImage(lying).status(), "declared 17x12 but the PNG data is 16x12");
}

TEST(ImageCodecTest, WrongChannelCountIsRejected) {
  const cv::Mat gray(8, 8, CV_8UC1, cv::Scalar(5));
  ExpectInvalid(EncodeColorImage(gray, ImageEncoding::kRawRgb8).status(), "expected 3 channel(s)");
  ExpectInvalid(EncodeDepthImage(MakeColor(8, 8), ImageEncoding::kRawDepthF32).status(),
                "expected 1 channel(s)");
  // A color PNG is not a depth image, and a 16-bit depth PNG is not a color image.
  absl::StatusOr<EncodedImage> color_png = EncodeColorImage(MakeColor(8, 8), ImageEncoding::kPng);
  absl::StatusOr<EncodedImage> depth_png = EncodeDepthImage(MakeDepth(8, 8), ImageEncoding::kPng);
  ASSERT_TRUE(color_png.ok() && depth_png.ok());
  ExpectInvalid(DecodeDepthImage(*color_png).status(), "16-bit grayscale");
  ExpectInvalid(DecodeColorImage(*depth_png).status(), "8-bit with 3 (RGB) or 4 (RGBA)");
}

TEST(ImageCodecTest, EncodingMustFitTheCall) {
  ExpectInvalid(EncodeDepthImage(MakeDepth(4, 4), ImageEncoding::kJpeg).status(), "not a depth encoding");
  ExpectInvalid(EncodeColorImage(MakeColor(4, 4), ImageEncoding::kRawDepthF32).status(),
                "not a color encoding");
  EncodedImage depth{4, 4, ImageEncoding::kRawDepthF32, std::string(64, '\0')};
  ExpectInvalid(DecodeColorImage(depth).status(), "not a color encoding");
  ExpectInvalid(EncodeColorImage(MakeColor(4, 4), ImageEncoding::kJpeg, 0).status(), "jpeg_quality");
}

TEST(ImageCodecTest, LimitsAreEnforcedBeforeDecoding) {
  ImageLimits limits;
  limits.max_pixels = 100;
  EncodedImage big{11, 10, ImageEncoding::kRawRgb8, std::string(330, '\0')};
  ExpectInvalid(DecodeColorImage(big, limits).status(), "exceeds the limit of 100 pixels");
  limits.max_pixels = 1000;
  limits.max_bytes = 200;
  ExpectInvalid(DecodeColorImage(big, limits).status(), "330 bytes exceeds the limit of 200");
  ExpectInvalid(EncodeColorImage(MakeColor(11, 10), ImageEncoding::kRawRgb8, 90, limits).status(),
                "exceeds the limit of 200");
  EncodedImage empty{0, 10, ImageEncoding::kRawRgb8, ""};
  ExpectInvalid(DecodeColorImage(empty).status(), "must be positive");
}

TEST(ImageCodecTest, PngClaimingHugeSizeIsRejectedWithoutDecoding) {
  absl::StatusOr<EncodedImage> png = EncodeColorImage(MakeColor(16, 16), ImageEncoding::kPng);
  ASSERT_TRUE(png.ok());
  EncodedImage bomb = *png;
  // Rewrite IHDR to claim 60000 x 60000 and declare the same in the header.
  const unsigned char huge[4] = {0x00, 0x00, 0xEA, 0x60};
  std::memcpy(&bomb.data[16], huge, 4);
  std::memcpy(&bomb.data[20], huge, 4);
  bomb.width = 60000;
  bomb.height = 60000;
  ExpectInvalid(DecodeColorImage(bomb).status(), "exceeds the limit");
}

TEST(ImageCodecTest, NonContinuousInputIsPacked) {
  const cv::Mat big = MakeColor(20, 20);
  const cv::Mat roi = big(cv::Rect(2, 3, 7, 5));
  ASSERT_FALSE(roi.isContinuous());
  absl::StatusOr<EncodedImage> encoded = EncodeColorImage(roi, ImageEncoding::kRawRgb8);
  ASSERT_TRUE(encoded.ok());
  EXPECT_EQ(MaxAbsDiff(*DecodeColorImage(*encoded), roi), 0.0);
}

TEST(ImageCodecTest, EncodingNames) {
  EXPECT_EQ(ImageEncodingName(ImageEncoding::kRawDepthU16Mm), "RAW_DEPTH_U16_MM");
  EXPECT_EQ(ImageEncodingName(ImageEncoding::kJpeg), "JPEG");
}

}  // namespace
}  // namespace exs2d
