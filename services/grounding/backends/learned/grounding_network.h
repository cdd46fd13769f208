// The learned single-arm agent's network (Transporter / CLIPort-style, trained from single-arm
// demonstrations; services/grounding/backends/learned/README.md): three streams, all conditioned on the
// subtask through a learned token embedding (no pretrained CLIP can be had here) and guided by the SA-Map
// masks of the subtask's object and target.
//
//   pick      U-Net FCN, in [B, 5, H, W]  (R, G, B, height, pick-object mask)          → pick logits [B, 1,
//   H, W] place     U-Net FCN, in [B, 7, H, W]  (R, G, B, height, target mask, pick-object
//                                          mask, Gaussian at the chosen pick pixel)     → place logits [B, 1,
//                                          H, W]
//   rotation  Transporter-style correlation of crops at full resolution: the object crop around the pick
//             pixel turned by each of R angles (2πk/R, counter-clockwise about world z) against the target
//             crop around the place pixel; in [B·R, 5, C, C] and [B, 5, C, C]        → rotation logits [B, R]
//
// Together they are the place Q-map over pixels × rotations, factorised as Q(p, k) = Q_place(p) +
// Q_rot(k | p) and decoded at the best place pixel. The FCNs run at half the heightmap resolution
// (network_input.h); the rotation crops at full resolution.
//
// Conditioning: the subtask's tokens (subtask_vocabulary.h) are averaged through an embedding table and
// turned by one linear layer per FiLM site into per-channel scale and shift (Perez et al.), at full and at
// bottleneck resolution of each FCN and on the rotation features.
//
// Rotation guidance (NetworkShape::rotation_guidance; model files from before it load without it): two
// terms are added to the correlation's rotation logits.
//   - a turn prior, one linear layer from the subtask embedding to R logits. The correlation compares the
//     turned object with the target, so it cannot say "keep the yaw" when the target does not fix one (a
//     block into a round bowl, a letter into a zone: every turn looks alike, and the demonstrator kept the
//     yaw); the prior learns that from the subtask.
//   - the SA-Map mask overlap: IoU(object mask turned by 2πk/R, target mask), both cut from the crops'
//     mask channels, times a learned weight, for the samples whose masks are the detection's (mask mode
//     ADAPTIVE; the weight is 0 for FIXED squares and NONE). A kit piece and its hole overlap best at the
//     right turn whatever the shape, so the turn generalises to shapes the demonstrations never showed.
//
// Thread-safety: a module is not safe for concurrent forward passes that train; inference under
// torch::NoGradGuard on a module in eval() mode is safe from many threads (no state is written).
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_GROUNDING_NETWORK_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_GROUNDING_NETWORK_H_

#include <string>

#include <torch/torch.h>

namespace exs2d::grounding::learned {

// Architecture hyper-parameters, saved with the weights (a model file carries its own shape).
struct NetworkShape {
  int vocabulary_size = 0;  // Token ids 0..vocabulary_size-1 (id 0 is padding).
  int embedding_dim = 32;
  // FCN channels at the input resolution and after each of the three 2x downsamplings.
  int channels[4] = {16, 24, 32, 48};
  int rotations = 36;       // R.
  int crop_px = 48;         // C: rotation crop side at full resolution (multiple of 16).
  int rotation_channels = 16;
  bool rotation_guidance = false;  // Turn prior + mask overlap in the rotation stream (see above).
};

inline constexpr int kPickInputChannels = 5;
inline constexpr int kPlaceInputChannels = 7;
inline constexpr int kCropChannels = 5;

// A U-Net (one convolution per decoder stage) with FiLM conditioning at the first and the bottleneck stage.
class FcnStreamImpl : public torch::nn::Module {
 public:
  FcnStreamImpl(int in_channels, const int (&channels)[4], int embedding_dim);
  // x [B, in, H, W] with H, W multiples of 8; embedding [B, E]. Returns logits [B, 1, H, W].
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& embedding);

 private:
  torch::nn::Sequential enc1_{nullptr}, enc2_{nullptr}, enc3_{nullptr}, bottleneck_{nullptr};
  torch::nn::Sequential dec3_{nullptr}, dec2_{nullptr}, dec1_{nullptr};  // One 3x3 convolution + ReLU each.
  torch::nn::Conv2d head_{nullptr};
  torch::nn::Linear film1_{nullptr}, film_bottleneck_{nullptr};
};
TORCH_MODULE(FcnStream);

// The rotation stream: an object encoder applied to the R turned object crops, a target encoder, and their
// correlation (dot product of the spatial feature maps) as the logit of each rotation.
class RotationStreamImpl : public torch::nn::Module {
 public:
  RotationStreamImpl(int channels, int embedding_dim, int rotations, bool guidance);
  // object_crops [B·R, 5, C, C] (already turned), target_crops [B, 5, C, C], embedding [B, E];
  // mask_guidance [B] float, 1 where the crops' mask channels are the detection's masks, else 0 (ignored
  // without rotation guidance; an undefined tensor means 0). Returns [B, R].
  torch::Tensor forward(const torch::Tensor& object_crops, const torch::Tensor& target_crops,
                        const torch::Tensor& embedding, int rotations,
                        const torch::Tensor& mask_guidance = torch::Tensor());

 private:
  torch::nn::Sequential object_encoder_{nullptr}, target_encoder_{nullptr};
  torch::nn::Linear film_{nullptr};
  torch::nn::Linear turn_prior_{nullptr};  // With guidance only.
  torch::Tensor mask_weight_;              // [1], with guidance only.
};

// IoU of each turned object crop's mask channel with the target crop's: [B, R] in 0..1.
torch::Tensor CropMaskOverlap(const torch::Tensor& object_crops, const torch::Tensor& target_crops,
                              int rotations);
TORCH_MODULE(RotationStream);

class GroundingNetworkImpl : public torch::nn::Module {
 public:
  explicit GroundingNetworkImpl(const NetworkShape& shape);

  const NetworkShape& shape() const { return shape_; }
  // tokens [B, T] int64 token ids, 0 = padding (at least one non-padding token per row). Returns [B, E].
  torch::Tensor Embed(const torch::Tensor& tokens);

  FcnStream pick{nullptr};
  FcnStream place{nullptr};
  RotationStream rotation{nullptr};

 private:
  NetworkShape shape_;
  torch::nn::Embedding embedding_{nullptr};
};
TORCH_MODULE(GroundingNetwork);

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_GROUNDING_NETWORK_H_
