// A renderer handed from a deleted world to a new one (SimRendererPool) renders the new world exactly as a
// fresh renderer does. Its own binary: the pool is process-wide, and the first world here must get a fresh
// one.
#include "services/arm_gateway/backends/sim/sim_renderer_pool.h"

#include <memory>
#include <vector>

#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

namespace exs2d::arm_gateway::sim {
namespace {

// Captures one frame of a world holding `objects`; the world is deleted on return (its renderer is pooled).
RgbdFrame CaptureOnce(const SimWorldConfig& config, const std::vector<SimObjectSpec>& objects) {
  auto world = SimWorld::Create(config);
  EXPECT_TRUE(world.ok()) << world.status();
  EXPECT_TRUE((*world)->Reset(objects, 1).ok());
  absl::StatusOr<RgbdFrame> frame = (*world)->Capture();
  EXPECT_TRUE(frame.ok()) << frame.status();
  return *frame;
}

TEST(SimRendererPoolTest, APooledRendererDrawsANewWorldLikeAFreshOne) {
  auto config = testing::DefaultCellConfig();
  ASSERT_TRUE(config.ok()) << config.status();
  ASSERT_EQ(SimRendererPool::Global().size(), 0);
  const std::vector<SimObjectSpec> blocks = {testing::MakeBlock("a", 0.25, 0.15, 0.0),
                                             testing::MakeBlock("b", 0.35, -0.10, 0.0)};
  const std::vector<SimObjectSpec> other = {testing::MakeBlock("c", 0.30, 0.0, 0.0, 0.06)};

  const RgbdFrame fresh = CaptureOnce(*config, blocks);
  EXPECT_EQ(SimRendererPool::Global().size(), 1);
  CaptureOnce(*config, other);  // The pooled renderer draws another model in between.
  EXPECT_EQ(SimRendererPool::Global().size(), 1);
  const RgbdFrame pooled = CaptureOnce(*config, blocks);

  ASSERT_EQ(pooled.rgb.size(), fresh.rgb.size());
  EXPECT_TRUE(pooled.rgb == fresh.rgb) << "colour differs";
  EXPECT_TRUE(pooled.depth_m == fresh.depth_m) << "depth differs";
}

TEST(SimRendererPoolTest, KeepsAtMostItsCapacityAndOnlyHandsOutMatchingSizes) {
  SimRendererPool pool(1);
  auto small = SimRenderer::Create(64, 48);
  auto large = SimRenderer::Create(128, 96);
  ASSERT_TRUE(small.ok() && large.ok());
  pool.Give(std::move(*small));
  pool.Give(std::move(*large));  // Over capacity: destroyed.
  EXPECT_EQ(pool.size(), 1);
  EXPECT_EQ(pool.Take(128, 96), nullptr);
  std::unique_ptr<SimRenderer> taken = pool.Take(64, 48);
  ASSERT_NE(taken, nullptr);
  EXPECT_EQ(taken->width_px(), 64);
  EXPECT_EQ(pool.size(), 0);
}

}  // namespace
}  // namespace exs2d::arm_gateway::sim
