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
  obs.color_rgb8 = cv::Mat();
  EXPECT_THAT(ValidateObservation(obs).message(), HasSubstr("observation.color is empty"));
}

TEST(ObservationTest, WrongTypesAreRejected) {
  Observation obs = Valid();
  obs.depth_m.convertTo(obs.depth_m, CV_16U);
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
  obs.camera_in_world.linear() *= 1.1;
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
  EXPECT_TRUE(good->linear().isApprox(testing::DefaultCellCamera().camera_in_world.linear(), 1e-6));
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

TEST(ObservationTest, AnObservationWithADepthRangeKeepsItsIntrinsics) {
  const Observation rendered = Valid();
  absl::StatusOr<Observation> obs = ObservationFromDecoded(rendered, "observation");
  ASSERT_TRUE(obs.ok()) << obs.status();
  EXPECT_EQ(obs->intrinsics, rendered.intrinsics);
}

// An unset depth bound (0) becomes "no limit"; a set one is kept.
TEST(ObservationTest, AnUnsetDepthBoundBecomesNoLimit) {
  struct Case {
    double depth_max_m;
    double want_max_m;
  };
  for (const Case& c : {Case{0.0, 1e6}, Case{3.0, 3.0}}) {
    Observation decoded = Valid();
    decoded.intrinsics.depth_min_m = 0.0;
    decoded.intrinsics.depth_max_m = c.depth_max_m;
    absl::StatusOr<Observation> obs = ObservationFromDecoded(decoded, "observation");
    ASSERT_TRUE(obs.ok()) << obs.status();
    EXPECT_EQ(obs->intrinsics.depth_min_m, 1e-6) << c.depth_max_m;
    EXPECT_EQ(obs->intrinsics.depth_max_m, c.want_max_m) << c.depth_max_m;
    EXPECT_EQ(obs->intrinsics.fx_px, decoded.intrinsics.fx_px);
  }
}

TEST(ObservationTest, AnUnusableObservationIsRefusedNamingTheField) {
  Observation decoded = Valid();
  decoded.intrinsics.height_px = 240;
  absl::StatusOr<Observation> obs = ObservationFromDecoded(decoded, "request.observation");
  EXPECT_EQ(obs.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(obs.status().message(), HasSubstr("request.observation: observation.intrinsics size"));
}

}  // namespace
}  // namespace exs2d::grounding
