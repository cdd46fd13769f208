#include "services/grounding/perception/observation.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding {
namespace {

using ::testing::HasSubstr;

Observation Valid() { return testing::SyntheticScene().Render(); }

TEST(ObservationTest, RenderedObservationIsValid) { EXPECT_TRUE(ValidateObservation(Valid()).ok()); }

TEST(ObservationTest, EmptyImagesAreRejected) {
  Observation obs = Valid();
  obs.color = cv::Mat();
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("observation.color is empty"));
}

TEST(ObservationTest, WrongTypesAreRejected) {
  Observation obs = Valid();
  obs.depth.convertTo(obs.depth, CV_16U);
  EXPECT_EQ(ValidateObservation(obs).code(), absl::StatusCode::kInvalidArgument);
}

TEST(ObservationTest, NonFiniteIntrinsicsAreRejected) {
  Observation obs = Valid();
  obs.intrinsics.fx_px = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("fx/fy"));
  obs = Valid();
  obs.intrinsics.cx_px = 5000;
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("cx/cy"));
}

TEST(ObservationTest, ScaledRotationIsRejected) {
  Observation obs = Valid();
  obs.world_from_camera.linear() *= 1.1;
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("not a proper rotation"));
}

TEST(ObservationTest, QuaternionMustBeUnit) {
  const auto bad = PoseFromPositionQuaternion({0, 0, 1}, 1.0, 1.0, 0.0, 0.0);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("not unit-norm"));
  const auto good = PoseFromPositionQuaternion({0.315, 0, 0.9}, 0.0, 0.70710678, -0.70710678, 0.0);
  ASSERT_TRUE(good.ok()) << good.status();
  // This quaternion is the default cell camera: camera z looks down.
  EXPECT_NEAR((good->linear() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-6);
  EXPECT_TRUE(good->linear().isApprox(testing::DefaultCellCamera().world_from_camera.linear(), 1e-6));
}

TEST(ObservationTest, DepthRangeMustBeOrdered) {
  Observation obs = Valid();
  obs.intrinsics.depth_min_m = 2.0;
  obs.intrinsics.depth_max_m = 1.0;
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("depth range"));
}

TEST(ObservationTest, IntrinsicsOfAnotherImageSizeAreRejected) {
  Observation obs = Valid();
  obs.intrinsics.width_px = 320;
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("size 320x480 differs from the 640x480 images"));
}

observation::DecodedObservation Decoded(const Observation& obs) {
  observation::DecodedObservation decoded;
  decoded.color_rgb8 = obs.color;
  decoded.depth_m = obs.depth;
  decoded.intrinsics = obs.intrinsics;
  decoded.camera_in_world = obs.world_from_camera;
  return decoded;
}

TEST(ObservationTest, DecodedObservationKeepsItsIntrinsicsAndDepthRange) {
  const Observation rendered = Valid();
  absl::StatusOr<Observation> obs = ObservationFromDecoded(Decoded(rendered), "observation");
  ASSERT_TRUE(obs.ok()) << obs.status();
  EXPECT_EQ(obs->intrinsics, rendered.intrinsics);
}

TEST(ObservationTest, DecodedObservationWithoutDepthBoundsAcceptsEveryPositiveDepth) {
  observation::DecodedObservation decoded = Decoded(Valid());
  decoded.intrinsics.depth_min_m = 0.0;
  decoded.intrinsics.depth_max_m = 0.0;
  absl::StatusOr<Observation> obs = ObservationFromDecoded(decoded, "observation");
  ASSERT_TRUE(obs.ok()) << obs.status();
  EXPECT_EQ(obs->intrinsics.depth_min_m, 1e-6);
  EXPECT_EQ(obs->intrinsics.depth_max_m, 1e6);
  EXPECT_EQ(obs->intrinsics.fx_px, decoded.intrinsics.fx_px);
}

TEST(ObservationTest, DecodedObservationWithOnlyAnUpperBoundKeepsIt) {
  observation::DecodedObservation decoded = Decoded(Valid());
  decoded.intrinsics.depth_min_m = 0.0;
  decoded.intrinsics.depth_max_m = 3.0;
  absl::StatusOr<Observation> obs = ObservationFromDecoded(decoded, "observation");
  ASSERT_TRUE(obs.ok()) << obs.status();
  EXPECT_EQ(obs->intrinsics.depth_min_m, 1e-6);
  EXPECT_EQ(obs->intrinsics.depth_max_m, 3.0);
}

TEST(ObservationTest, DecodedObservationIsRefusedNamingTheField) {
  observation::DecodedObservation decoded = Decoded(Valid());
  decoded.intrinsics.height_px = 240;
  absl::StatusOr<Observation> obs = ObservationFromDecoded(decoded, "request.observation");
  EXPECT_EQ(obs.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(obs.status().message(), HasSubstr("request.observation: observation.intrinsics size"));
}

}  // namespace
}  // namespace exs2d::grounding
