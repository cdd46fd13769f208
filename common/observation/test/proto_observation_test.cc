#include "common/observation/proto_observation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::observation {
namespace {

using ::testing::HasSubstr;

RgbdObservation MakeObservation() {
  RgbdObservation o;
  o.intrinsics = {64, 48, 45.0, 45.0, 32.0, 24.0, 0.01, 10.0};
  o.color_rgb8 = cv::Mat(48, 64, CV_8UC3, cv::Scalar(255, 87, 89));
  o.depth_m = cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.9f));
  o.depth_m.at<float>(3, 4) = 0.0f;
  o.camera_in_world.translation() << 0.3, 0.0, 0.9;
  o.capture_time = absl::FromUnixMillis(1'800'000'000'123);
  o.world_id = "w1";
  return o;
}

TEST(ProtoObservationTest, RawEncodingsRoundTripExactly) {
  auto wire = Encode(MakeObservation(), ImageEncoding::kRawRgb8, ImageEncoding::kRawDepthF32);
  ASSERT_TRUE(wire.ok()) << wire.status();
  auto back = Decode(*wire, "observation");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(cv::norm(back->color_rgb8, MakeObservation().color_rgb8, cv::NORM_INF), 0.0);
  EXPECT_EQ(back->depth_m.at<float>(10, 10), 0.9f);
  EXPECT_EQ(back->depth_m.at<float>(3, 4), 0.0f);
  EXPECT_EQ(back->world_id, "w1");
  EXPECT_EQ(back->capture_time, absl::FromUnixMillis(1'800'000'000'123));
  EXPECT_TRUE(back->camera_in_world.isApprox(MakeObservation().camera_in_world));
}

TEST(ProtoObservationTest, JpegColorAndMillimeterDepthDecodeClose) {
  auto wire = Encode(MakeObservation(), ImageEncoding::kJpeg, ImageEncoding::kRawDepthU16Mm);
  ASSERT_TRUE(wire.ok()) << wire.status();
  auto back = Decode(*wire, "observation");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_NEAR(back->depth_m.at<float>(10, 10), 0.9f, 1e-3);
  EXPECT_LT(cv::norm(back->color_rgb8, MakeObservation().color_rgb8, cv::NORM_INF), 12.0);
}

TEST(ProtoObservationTest, SizeMismatchWithIntrinsicsNamesTheImage) {
  auto wire = Encode(MakeObservation(), ImageEncoding::kRawRgb8, ImageEncoding::kRawDepthF32);
  ASSERT_TRUE(wire.ok());
  wire->mutable_intrinsics()->set_width(640);
  wire->mutable_intrinsics()->set_cx_px(320);
  auto back = Decode(*wire, "observation");
  EXPECT_EQ(back.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(back.status().message(), HasSubstr("observation.color"));
}

TEST(ProtoObservationTest, MissingDepthBadFocalAndCorruptBytesAreInvalidArgument) {
  auto wire = Encode(MakeObservation(), ImageEncoding::kPng, ImageEncoding::kRawDepthF32);
  ASSERT_TRUE(wire.ok());
  common::v1::Observation no_depth = *wire;
  no_depth.clear_depth();
  EXPECT_THAT(Decode(no_depth, "o").status().message(), HasSubstr("o.depth: required"));
  common::v1::Observation bad_focal = *wire;
  bad_focal.mutable_intrinsics()->set_fx_px(-1);
  EXPECT_THAT(Decode(bad_focal, "o").status().message(), HasSubstr("fx_px"));
  common::v1::Observation corrupt = *wire;
  corrupt.mutable_color()->set_data("not a png");
  auto status = Decode(corrupt, "o").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("o.color"));
  common::v1::Observation unspecified = *wire;
  unspecified.mutable_depth()->set_encoding(common::v1::IMAGE_ENCODING_UNSPECIFIED);
  EXPECT_THAT(Decode(unspecified, "o").status().message(), HasSubstr("o.depth.encoding"));
}

}  // namespace
}  // namespace exs2d::observation
