// The learned agent's rotation stream with guidance (grounding_network.h): the SA-Map mask overlap peaks at
// the turn that lays the object on its target, it acts only where the masks are the detection's, and the
// turn prior and mask weight exist only in a guided network (older model files load without them).
#include "services/grounding/backends/learned/grounding_network.h"

#include <gtest/gtest.h>

#include "services/grounding/backends/learned/network_input.h"

namespace exs2d::grounding::learned {
namespace {

// An L of 1-valued mask cells (a 12 px bar along +x and a 12 px bar along +y from the corner) at `center`,
// turned by quarter turns (each +90° about z: +x → +y).
void DrawL(torch::Tensor mask, int center_row, int center_col, int quarter_turns) {
  for (int t = 0; t < 12; ++t) {
    for (int w = 0; w < 3; ++w) {
      int cells[2][2] = {{w, t}, {t, w}};  // (d_row, d_col) of the two bars before turning.
      for (auto& cell : cells) {
        int dr = cell[0], dc = cell[1];
        for (int q = 0; q < quarter_turns; ++q) {
          const int new_dr = dc, new_dc = -dr;  // +90°: (x, y) → (-y, x), rows are y, cols are x.
          dr = new_dr;
          dc = new_dc;
        }
        mask[center_row + dr][center_col + dc] = 1.0f;
      }
    }
  }
}

TEST(GroundingNetworkTest, MaskOverlapPeaksAtTheTurnThatLaysTheObjectOnItsTarget) {
  torch::Tensor full = torch::zeros({1, 6, 96, 96});
  DrawL(full[0][4], 30, 30, 0);  // The object, unturned.
  DrawL(full[0][5], 60, 60, 1);  // Its target outline, a quarter turn on.
  const int rotations = 36;
  torch::Tensor overlap =
      CropMaskOverlap(ObjectCrops(full, torch::tensor({30.0f, 30.0f}).view({1, 2}), 48, rotations),
                      TargetCrops(full, torch::tensor({60.0f, 60.0f}).view({1, 2}), 48), rotations);
  ASSERT_EQ(overlap.sizes(), (std::vector<int64_t>{1, rotations}));
  EXPECT_EQ(overlap[0].argmax().item<int64_t>(), rotations / 4);  // +90°.
  // Crops centred on a pixel sample between pixels (bilinear), so thin bars blur: far from 1, but clear.
  EXPECT_GT(overlap[0][rotations / 4].item<float>(), 0.6f);
  EXPECT_GT(overlap[0][rotations / 4].item<float>(), 2.0f * overlap[0][0].item<float>());
}

TEST(GroundingNetworkTest, GuidanceAddsTheWeightedOverlapOnlyWhereTheMasksAreTheDetections) {
  NetworkShape shape;
  shape.vocabulary_size = 3;
  shape.rotations = 8;
  shape.crop_px = 16;
  shape.rotation_guidance = true;
  torch::manual_seed(5);
  GroundingNetwork network(shape);
  network->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor objects = torch::rand({2 * 8, kCropChannels, 16, 16});
  torch::Tensor targets = torch::rand({2, kCropChannels, 16, 16});
  torch::Tensor embedding = network->Embed(torch::tensor({1L, 2L, 2L, 0L}).view({2, 2}));
  torch::Tensor without = network->rotation->forward(objects, targets, embedding, 8, torch::zeros({2}));
  torch::Tensor with =
      network->rotation->forward(objects, targets, embedding, 8, torch::tensor({1.0f, 0.0f}));
  torch::Tensor overlap = CropMaskOverlap(objects, targets, 8);
  EXPECT_TRUE(torch::allclose(with[0] - without[0], 10.0f * overlap[0], 1e-4, 1e-4));  // Initial weight 10.
  EXPECT_TRUE(torch::equal(with[1], without[1]));
}

TEST(GroundingNetworkTest, OnlyAGuidedNetworkHasATurnPriorAndAMaskWeight) {
  NetworkShape shape;
  shape.vocabulary_size = 3;
  auto has = [](GroundingNetwork& network, const std::string& name) {
    for (const auto& item : network->named_parameters()) {
      if (item.key() == name) return true;
    }
    return false;
  };
  GroundingNetwork plain(shape);
  EXPECT_FALSE(has(plain, "rotation.turn_prior.weight"));
  EXPECT_FALSE(has(plain, "rotation.mask_weight"));
  shape.rotation_guidance = true;
  GroundingNetwork guided(shape);
  EXPECT_TRUE(has(guided, "rotation.turn_prior.weight"));
  EXPECT_TRUE(has(guided, "rotation.mask_weight"));
}

}  // namespace
}  // namespace exs2d::grounding::learned
