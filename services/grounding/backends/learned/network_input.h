// Tensors the learned agent's network reads (grounding_network.h), made from one heightmap and the SA-Map
// masks, identically at training and at serving time.
//
// The grid is grounding's heightmap of the request's workspace (classical pixel size, 3.125 mm): rows
// along world +y, columns along +x. It is zero-padded at the bottom and right to a multiple of 16 pixels
// (the FCNs downsample three times from half resolution), so the network is not tied to one cell's
// workspace size. Channels: R, G, B as (x / 255 - 0.18877631) / 0.07276466 and height as
// (h - 0.00509261) / 0.00903967 (Ravens' normalisation, model_contracts.h), then masks as 0/1.
//
// The FCN streams see the stack average-pooled 2x (6.25 mm cells; a documented change of the model
// backend's 320 x 160 contract, for CPU training). The rotation crops are cut at full resolution around a
// pixel and turned with bilinear sampling; a crop turned by θ shows its content turned by +θ about world z
// (counter-clockwise seen from above), which is how the held object turns when place yaw exceeds pick yaw.
//
// Thread-safety: pure functions.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_NETWORK_INPUT_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_NETWORK_INPUT_H_

#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "services/grounding/perception/heightmap.h"

namespace exs2d::grounding::learned {

inline constexpr int kGridMultiple = 16;

// The scene at full resolution: [6, H, W] = R, G, B, height, pick-object mask, target mask (padded).
struct SceneStack {
  torch::Tensor full;
  int rows = 0;  // Unpadded grid size.
  int cols = 0;
};

// CV_8U grid-sized masks (0 / non-zero); an empty cv::Mat means "the whole grid" (mask mode none).
// INVALID_ARGUMENT when a mask's size differs from the heightmap's.
absl::StatusOr<SceneStack> MakeSceneStack(const Heightmap& heightmap, const cv::Mat& pick_mask,
                                          const cv::Mat& target_mask);

// Half-resolution FCN inputs from a (possibly augmented) full-resolution stack [B, 6, H, W]:
//   pick  [B, 5, H/2, W/2]  R, G, B, height, pick mask
//   place [B, 7, H/2, W/2]  R, G, B, height, target mask, pick mask, Gaussian (σ = 1 cell) at pick_half
// pick_half: [B, 2] float (row, col) of the chosen pick in half-resolution cells.
torch::Tensor PickInput(const torch::Tensor& full);
torch::Tensor PlaceInput(const torch::Tensor& full, const torch::Tensor& pick_half);

// Crops for the rotation stream from the full stack [B, 6, H, W] at full-resolution pixel centres
// (row, col) [B, 2]: objects [B·R, 5, C, C] (R, G, B, height, pick mask) around `pick`, turned by 2πk/R
// for k = 0..R-1; targets [B, 5, C, C] (R, G, B, height, target mask) around `place`, unturned.
torch::Tensor ObjectCrops(const torch::Tensor& full, const torch::Tensor& pick, int crop_px, int rotations);
torch::Tensor TargetCrops(const torch::Tensor& full, const torch::Tensor& place, int crop_px);

// A rigid SE(2) transform of the whole stack about the grid centre (training augmentation): rotation by
// `angle_rad` (counter-clockwise about world z) then a shift by (d_row, d_col) pixels. Masks stay 0/1.
// Returns the transformed stack; `points` [B, 2] (row, col) are mapped the same way in place.
torch::Tensor TransformStack(const torch::Tensor& full, double angle_rad, double d_row, double d_col,
                             std::vector<torch::Tensor*> points);

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_NETWORK_INPUT_H_
