// CameraIntrinsics equality: the demo writer refuses a step whose camera differs from its header's, so a
// difference in any one field must make two intrinsics unequal.
#include "common/geometry/camera_intrinsics.h"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

namespace exs2d::geometry {
namespace {

CameraIntrinsics Sample() { return CameraIntrinsics{640, 480, 450.0, 451.0, 320.0, 240.0, 0.01, 10.0}; }

TEST(CameraIntrinsicsTest, EqualWhenEveryFieldIsEqual) {
  EXPECT_TRUE(Sample() == Sample());
  EXPECT_FALSE(Sample() != Sample());
}

TEST(CameraIntrinsicsTest, UnequalWhenAnyOneFieldDiffers) {
  const std::vector<std::function<void(CameraIntrinsics&)>> changes = {
      [](CameraIntrinsics& k) { k.width_px += 1; },      [](CameraIntrinsics& k) { k.height_px += 1; },
      [](CameraIntrinsics& k) { k.fx_px += 0.5; },       [](CameraIntrinsics& k) { k.fy_px += 0.5; },
      [](CameraIntrinsics& k) { k.cx_px += 0.5; },       [](CameraIntrinsics& k) { k.cy_px += 0.5; },
      [](CameraIntrinsics& k) { k.depth_min_m += 0.1; }, [](CameraIntrinsics& k) { k.depth_max_m += 0.1; },
  };
  for (size_t i = 0; i < changes.size(); ++i) {
    CameraIntrinsics changed = Sample();
    changes[i](changed);
    EXPECT_FALSE(changed == Sample()) << "field " << i;
    EXPECT_TRUE(changed != Sample()) << "field " << i;
  }
}

}  // namespace
}  // namespace exs2d::geometry
