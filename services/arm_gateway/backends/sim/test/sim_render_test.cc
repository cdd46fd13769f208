#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

namespace exs2d::arm_gateway::sim {
namespace {

class SimRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = testing::DefaultCellConfig();
    ASSERT_TRUE(config.ok()) << config.status();
    config_ = *config;
    auto world = SimWorld::Create(config_);
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = *std::move(world);
  }
  // Pinhole projection of a world point with the configured camera (OpenCV pixel convention).
  Eigen::Vector2d Project(const Eigen::Vector3d& world_point, const SimCameraSpec& cam) const {
    const Eigen::Vector3d xc = cam.pose.orientation.conjugate() * (world_point - cam.pose.position_m);
    return {cam.intrinsics.fx_px * xc.x() / xc.z() + cam.intrinsics.cx_px,
            cam.intrinsics.fy_px * xc.y() / xc.z() + cam.intrinsics.cy_px};
  }
  static const std::uint8_t* Pixel(const RgbdFrame& f, int row, int col) {
    return &f.rgb[(static_cast<size_t>(row) * f.width_px + col) * 3];
  }
  static float Depth(const RgbdFrame& f, int row, int col) {
    return f.depth_m[static_cast<size_t>(row) * f.width_px + col];
  }
  SimWorldConfig config_;
  std::unique_ptr<SimWorld> world_;
};

SimObjectSpec WhiteSlab(const std::string& id, double x_min, double x_max, double y_min, double y_max, double h) {
  SimObjectSpec slab;
  slab.id = id;
  slab.movable = false;
  SimBox box;
  box.size_m = Eigen::Vector3d(x_max - x_min, y_max - y_min, h);
  slab.boxes.push_back(box);
  slab.rgba = {1.0, 1.0, 1.0, 1.0};
  slab.pose.position_m = Eigen::Vector3d(0.5 * (x_min + x_max), 0.5 * (y_min + y_max), 0.5 * h);
  return slab;
}

TEST_F(SimRenderTest, DepthOfTheTableMatchesTheCameraHeight) {
  auto frame = world_->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  ASSERT_EQ(frame->width_px, 640);
  ASSERT_EQ(frame->height_px, 480);
  ASSERT_EQ(frame->rgb.size(), 640u * 480u * 3u);
  // The table top (z = 0) is a plane 0.90 m below the camera: z-depth is 0.90 everywhere on it (it ends at
  // x = 0.75 m, image row 20; beyond it the floor 0.75 m lower shows).
  for (const auto& [row, col] : {std::pair{240, 320}, {30, 320}, {460, 320}, {240, 40}, {240, 600}}) {
    EXPECT_NEAR(Depth(*frame, row, col), 0.90, 0.005) << row << "," << col;
    EXPECT_NEAR(Depth(*frame, row, col), 0.90, 2e-4) << row << "," << col;
  }
  // The table renders at its material colour (0.25 grey), lit head-on without highlights.
  const std::uint8_t* centre = Pixel(*frame, 240, 320);
  EXPECT_NEAR(centre[0], 64, 2);
  EXPECT_NEAR(centre[1], 64, 2);
  EXPECT_NEAR(Depth(*frame, 10, 320), 0.90 + 0.75, 0.005);
}

// The cloth (fold-cloth, SimObjectSpec::cloth) is seen as its skin: a flat square of its colour, 8 mm
// above the table in depth, its corners at the corner nodes' projections (what the classical grounder's
// corner grounding would read).
TEST_F(SimRenderTest, AClothIsSeenAsAFlatSquareOfItsColour) {
  SimObjectSpec cloth;
  cloth.id = "cloth";
  cloth.rgba = {1.0, 157.0 / 255.0, 167.0 / 255.0, 1.0};  // Tableau pink
  cloth.mass_kg = 0.04;
  cloth.cloth.count = 9;
  cloth.cloth.spacing_m = 0.0275;
  cloth.cloth.node_radius_m = 0.004;
  cloth.cloth.corner_state_ids = {"c0", "c1", "c2", "c3"};
  cloth.pose.position_m = Eigen::Vector3d(0.33, 0.0, 0.0);
  SimBox footprint;  // the caller's footprint; not built for a cloth
  footprint.size_m = Eigen::Vector3d(0.228, 0.228, 0.008);
  cloth.boxes.push_back(footprint);
  const absl::Status reset = world_->Reset({cloth}, 1);
  ASSERT_TRUE(reset.ok()) << reset;
  auto frame = world_->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  int pink = 0;
  for (int row = 0; row < frame->height_px; ++row) {
    for (int col = 0; col < frame->width_px; ++col) {
      const std::uint8_t* p = Pixel(*frame, row, col);
      pink += std::abs(p[0] - 255) < 12 && std::abs(p[1] - 157) < 12 && std::abs(p[2] - 167) < 12 ? 1 : 0;
    }
  }
  // 0.22 m between the corner nodes' centres plus a node radius each side: ~0.228 m square at 0.892 m.
  const double side_px = config_.camera.intrinsics.fx_px * 0.228 / 0.892;
  EXPECT_NEAR(pink, side_px * side_px, 0.08 * side_px * side_px);
  const Eigen::Vector2d centre = Project(Eigen::Vector3d(0.33, 0.0, 0.008), config_.camera);
  const int row = static_cast<int>(std::lround(centre.y()));
  const int col = static_cast<int>(std::lround(centre.x()));
  EXPECT_NEAR(Depth(*frame, row, col), 0.90 - 0.008, 0.0015);
  for (const ObjectState& state : world_->ObjectStates()) {
    if (state.id.size() != 2) continue;  // the corners c0..c3
    const Eigen::Vector2d uv = Project(state.pose.position_m, config_.camera);
    // A pixel 3 px inside the square from each corner's projection shows the cloth.
    const Eigen::Vector2d inward = (centre - uv).normalized() * 3.0 * std::sqrt(2.0);
    const std::uint8_t* p = Pixel(*frame, static_cast<int>(std::lround(uv.y() + inward.y())),
                                  static_cast<int>(std::lround(uv.x() + inward.x())));
    EXPECT_NEAR(p[1], 157, 12) << state.id;
  }
}

TEST_F(SimRenderTest, KnownWorldPointAppearsAtItsProjectedPixel) {
  SimObjectSpec block = testing::MakeBlock("block", 0.40, 0.12, 0.0, 0.04);
  block.rgba = {89.0 / 255.0, 169.0 / 255.0, 79.0 / 255.0, 1.0};  // Tableau green
  ASSERT_TRUE(world_->Reset({block}, 1).ok());
  auto frame = world_->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  const Eigen::Vector2d uv = Project(Eigen::Vector3d(0.40, 0.12, 0.04), config_.camera);
  // Image columns run along world -y and rows along world -x.
  EXPECT_LT(uv.x(), 320.0);
  EXPECT_LT(uv.y(), 240.0);
  const int col = static_cast<int>(std::lround(uv.x()));
  const int row = static_cast<int>(std::lround(uv.y()));
  const std::uint8_t* p = Pixel(*frame, row, col);
  EXPECT_NEAR(p[0], 89, 2);
  EXPECT_NEAR(p[1], 169, 2);
  EXPECT_NEAR(p[2], 79, 2);
  EXPECT_NEAR(Depth(*frame, row, col), 0.90 - 0.04, 5e-4);
  // Centroid of the green pixels = projected centre of the top face (the sides are hidden at this angle
  // only partly, so allow a pixel).
  double su = 0.0, sv = 0.0;
  int count = 0;
  for (int r = 0; r < frame->height_px; ++r) {
    for (int c = 0; c < frame->width_px; ++c) {
      const std::uint8_t* q = Pixel(*frame, r, c);
      if (std::abs(q[0] - 89) < 4 && std::abs(q[1] - 169) < 4 && std::abs(q[2] - 79) < 4) {
        su += c;
        sv += r;
        ++count;
      }
    }
  }
  ASSERT_GT(count, 300);  // about 20 x 20 px
  EXPECT_NEAR(su / count, uv.x(), 1.0);
  EXPECT_NEAR(sv / count, uv.y(), 1.0);
}

TEST_F(SimRenderTest, EdgesFallBetweenThePixelsThePinholeModelPredicts) {
  // A slab whose outer top edges project to u = 100.3 and v = 200.3: with pixel centres at integer
  // coordinates, column 100 / row 200 stay table and column 101 / row 201 are slab. A half-pixel error in
  // the frustum would flip one of them.
  const double h = 0.02;
  const double d = 0.90 - h;
  const double y_edge = (320.0 - 100.3) * d / 450.0;
  const double x_edge = 0.315 + (240.0 - 200.3) * d / 450.0;
  ASSERT_TRUE(world_->Reset({WhiteSlab("slab", x_edge - 0.1, x_edge, y_edge - 0.1, y_edge, h)}, 1).ok());
  auto frame = world_->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  auto white = [&](int row, int col) { return Pixel(*frame, row, col)[0] > 200; };
  EXPECT_FALSE(white(220, 100));
  EXPECT_TRUE(white(220, 101));
  EXPECT_FALSE(white(200, 120));
  EXPECT_TRUE(white(201, 120));

  // Moving the principal point by (+20, -10) px moves the image content by exactly that.
  SimCameraSpec shifted = config_.camera;
  shifted.intrinsics.cx_px += 20.0;
  shifted.intrinsics.cy_px -= 10.0;
  auto moved = world_->CaptureWith(shifted);
  ASSERT_TRUE(moved.ok()) << moved.status();
  EXPECT_FALSE(Pixel(*moved, 210, 120)[0] > 200);
  EXPECT_TRUE(Pixel(*moved, 210, 121)[0] > 200);
  EXPECT_FALSE(Pixel(*moved, 190, 140)[0] > 200);
  EXPECT_TRUE(Pixel(*moved, 191, 140)[0] > 200);
}

TEST_F(SimRenderTest, NoiseIsSeededAndHasTheRequestedSpread) {
  SimWorldConfig noisy = config_;
  noisy.camera.depth_noise_stddev_m = 0.003;
  noisy.camera.color_noise_stddev = 3.0;
  auto world = SimWorld::Create(noisy);
  ASSERT_TRUE(world.ok());
  ASSERT_TRUE((*world)->Reset({}, 7).ok());
  auto first = (*world)->Capture();
  ASSERT_TRUE((*world)->Reset({}, 7).ok());
  auto again = (*world)->Capture();
  ASSERT_TRUE((*world)->Reset({}, 8).ok());
  auto other = (*world)->Capture();
  ASSERT_TRUE(first.ok() && again.ok() && other.ok());
  EXPECT_EQ(first->depth_m, again->depth_m);
  EXPECT_EQ(first->rgb, again->rgb);
  EXPECT_NE(first->depth_m, other->depth_m);
  double sum = 0.0, sum2 = 0.0;
  const int n = 640 * 100;  // rows 100..199: all table
  for (int i = 0; i < n; ++i) {
    const double e = first->depth_m[640 * 100 + i] - 0.90;
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 1e-4);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.003, 2e-4);
}

TEST_F(SimRenderTest, WorldsRenderInParallelThreads) {
  auto other = SimWorld::Create(config_);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(world_->Reset({testing::MakeBlock("a", 0.30, 0.10, 0.0)}, 1).ok());
  ASSERT_TRUE((*other)->Reset({testing::MakeBlock("b", 0.40, -0.20, 0.0)}, 1).ok());
  auto reference_a = world_->Capture();
  auto reference_b = (*other)->Capture();
  ASSERT_TRUE(reference_a.ok() && reference_b.ok());
  std::vector<RgbdFrame> frames_a, frames_b;
  std::thread ta([&] {
    for (int i = 0; i < 3; ++i) frames_a.push_back(*world_->Capture());
  });
  std::thread tb([&] {
    for (int i = 0; i < 3; ++i) frames_b.push_back(*(*other)->Capture());
  });
  ta.join();
  tb.join();
  for (const RgbdFrame& f : frames_a) EXPECT_EQ(f.rgb, reference_a->rgb);
  for (const RgbdFrame& f : frames_b) EXPECT_EQ(f.rgb, reference_b->rgb);
  EXPECT_NE(reference_a->rgb, reference_b->rgb);
}

}  // namespace
}  // namespace exs2d::arm_gateway::sim
