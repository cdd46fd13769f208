#include "services/grounding/backends/learned/grounding_network.h"

#include <ATen/Context.h>
#include <ATen/ops/mkldnn_convolution.h>

#include <memory>

namespace exs2d::grounding::learned {
namespace {

namespace nn = torch::nn;

// In inference mode (serving, and training's validation, which decodes as serving does) every convolution
// runs through oneDNN. ATen 1.13 sends a single image under 20480 values (the FCNs' 36 x 14 and 18 x 7
// stages, the rotation stream's target crop) to its im2col path, which multiplies on Debian's reference
// BLAS: 1.0-1.4 ms per such layer against 0.05-0.08 ms in oneDNN, about a third of a GroundSubtask. The
// sums run in another order, so outputs move by ~1e-6 relative; the choices on the committed evaluation
// sample are the same (committed_weights_test.cc). Training keeps ATen's own choice.
torch::Tensor Convolve(nn::Conv2dImpl& conv, const torch::Tensor& x) {
  static const bool kOneDnn = at::hasMKLDNN();
  const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&conv.options.padding());
  if (!kOneDnn || !c10::InferenceMode::is_enabled() || padding == nullptr || conv.options.transposed()) {
    return conv.forward(x);
  }
  return at::mkldnn_convolution(x, conv.weight, conv.bias, **padding, *conv.options.stride(),
                                *conv.options.dilation(), conv.options.groups());
}

// 2 x 2 max pooling, stride 2, floor mode (torch::max_pool2d(x, 2)). In inference mode as the maximum of the
// four strided quarter views: ATen 1.13's max_pool2d always computes max_pool2d_with_indices, a scalar loop
// that also writes an int64 index per output, about a sixth of a GroundSubtask's libtorch time in the
// operator profile (bench/learned_profile_bench.cc --torch_profile). The maximum is exact (NaN propagates
// in both), so the values are bit for bit the same.
torch::Tensor MaxPool2(const torch::Tensor& x) {
  if (!c10::InferenceMode::is_enabled() || x.dim() != 4) return torch::max_pool2d(x, 2);
  const int64_t rows = x.size(2) / 2 * 2, cols = x.size(3) / 2 * 2;
  const torch::Tensor even = x.narrow(2, 0, rows).narrow(3, 0, cols);
  using torch::indexing::None;
  using torch::indexing::Slice;
  const torch::Tensor a = even.index({Slice(), Slice(), Slice(0, None, 2), Slice(0, None, 2)});
  const torch::Tensor b = even.index({Slice(), Slice(), Slice(0, None, 2), Slice(1, None, 2)});
  const torch::Tensor c = even.index({Slice(), Slice(), Slice(1, None, 2), Slice(0, None, 2)});
  const torch::Tensor d = even.index({Slice(), Slice(), Slice(1, None, 2), Slice(1, None, 2)});
  return torch::maximum(torch::maximum(a, b), torch::maximum(c, d));
}

bool IsPlainMaxPool2(const nn::MaxPool2dImpl& pool) {
  const auto& o = pool.options;
  return (*o.kernel_size())[0] == 2 && (*o.kernel_size())[1] == 2 && (*o.stride())[0] == 2 &&
         (*o.stride())[1] == 2 && (*o.padding())[0] == 0 && (*o.padding())[1] == 0 &&
         (*o.dilation())[0] == 1 && (*o.dilation())[1] == 1 && !o.ceil_mode();
}

// A Sequential of Conv2d, ReLU and MaxPool2d, with its convolutions through Convolve and its 2 x 2 pools
// through MaxPool2.
torch::Tensor Run(nn::Sequential& sequence, const torch::Tensor& input) {
  if (!c10::InferenceMode::is_enabled()) return sequence->forward(input);
  torch::Tensor x = input;
  for (const std::shared_ptr<nn::Module>& module : sequence->children()) {
    if (auto* conv = dynamic_cast<nn::Conv2dImpl*>(module.get())) {
      x = Convolve(*conv, x);
    } else if (auto* relu = dynamic_cast<nn::ReLUImpl*>(module.get())) {
      x = relu->forward(x);
    } else if (auto* pool = dynamic_cast<nn::MaxPool2dImpl*>(module.get())) {
      x = IsPlainMaxPool2(*pool) ? MaxPool2(x) : pool->forward(x);
    } else {
      return sequence->forward(input);  // A layer this does not know: ATen's kernels throughout.
    }
  }
  return x;
}

nn::Sequential Conv(int in, int out) {
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 3).padding(1)), nn::ReLU());
}

nn::Sequential ConvBlock(int in, int out) {
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 3).padding(1)), nn::ReLU(),
                        nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1)), nn::ReLU());
}

// FiLM: x * (1 + scale) + shift, scale and shift per channel from the embedding.
torch::Tensor Film(const torch::Tensor& x, nn::Linear& film, const torch::Tensor& embedding) {
  const int64_t channels = x.size(1);
  torch::Tensor params = film->forward(embedding);  // [B, 2C]
  torch::Tensor scale = params.narrow(1, 0, channels).unsqueeze(-1).unsqueeze(-1);
  torch::Tensor shift = params.narrow(1, channels, channels).unsqueeze(-1).unsqueeze(-1);
  return x * (1 + scale) + shift;
}

torch::Tensor Up(const torch::Tensor& x, const torch::Tensor& like) {
  return torch::nn::functional::interpolate(
      x, torch::nn::functional::InterpolateFuncOptions()
             .size(std::vector<int64_t>{like.size(2), like.size(3)})
             .mode(torch::kNearest));
}

}  // namespace

FcnStreamImpl::FcnStreamImpl(int in_channels, const int (&channels)[4], int embedding_dim) {
  const int c1 = channels[0], c2 = channels[1], c3 = channels[2], c4 = channels[3];
  enc1_ = register_module("enc1", Conv(in_channels, c1));
  enc2_ = register_module("enc2", ConvBlock(c1, c2));
  enc3_ = register_module("enc3", ConvBlock(c2, c3));
  bottleneck_ = register_module("bottleneck", ConvBlock(c3, c4));
  dec3_ = register_module("dec3", Conv(c4 + c3, c3));
  dec2_ = register_module("dec2", Conv(c3 + c2, c2));
  dec1_ = register_module("dec1", Conv(c2 + c1, c1));
  head_ = register_module("head", nn::Conv2d(nn::Conv2dOptions(c1, 1, 1)));
  film1_ = register_module("film1", nn::Linear(embedding_dim, 2 * c1));
  film_bottleneck_ = register_module("film_bottleneck", nn::Linear(embedding_dim, 2 * c4));
}

torch::Tensor FcnStreamImpl::forward(const torch::Tensor& x, const torch::Tensor& embedding) {
  torch::Tensor e1 = Film(Run(enc1_, x), film1_, embedding);
  torch::Tensor e2 = Run(enc2_, MaxPool2(e1));
  torch::Tensor e3 = Run(enc3_, MaxPool2(e2));
  torch::Tensor b = Film(Run(bottleneck_, MaxPool2(e3)), film_bottleneck_, embedding);
  torch::Tensor d3 = Run(dec3_, torch::cat({Up(b, e3), e3}, 1));
  torch::Tensor d2 = Run(dec2_, torch::cat({Up(d3, e2), e2}, 1));
  torch::Tensor d1 = Run(dec1_, torch::cat({Up(d2, e1), e1}, 1));
  return head_->forward(d1);
}

RotationStreamImpl::RotationStreamImpl(int channels, int embedding_dim, int rotations, bool guidance) {
  auto encoder = [&]() {
    return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(kCropChannels, channels, 3).padding(1).stride(2)),
                          nn::ReLU(),
                          nn::Conv2d(nn::Conv2dOptions(channels, 2 * channels, 3).padding(1)), nn::ReLU(),
                          nn::MaxPool2d(2),
                          nn::Conv2d(nn::Conv2dOptions(2 * channels, 2 * channels, 3).padding(1)), nn::ReLU(),
                          nn::MaxPool2d(2),
                          nn::Conv2d(nn::Conv2dOptions(2 * channels, 2 * channels, 3).padding(1)));
  };
  object_encoder_ = register_module("object_encoder", encoder());
  target_encoder_ = register_module("target_encoder", encoder());
  film_ = register_module("film", nn::Linear(embedding_dim, 4 * channels));
  if (guidance) {
    turn_prior_ = register_module("turn_prior", nn::Linear(embedding_dim, rotations));
    // Zero at first: a network started from unguided weights decodes as before plus the overlap term.
    torch::NoGradGuard no_grad;
    turn_prior_->weight.zero_();
    turn_prior_->bias.zero_();
    // Starts strong enough for the overlap to matter (IoU differences between turns are ~0.1-0.5).
    mask_weight_ = register_parameter("mask_weight", torch::full({1}, 10.0));
  }
}

torch::Tensor CropMaskOverlap(const torch::Tensor& object_crops, const torch::Tensor& target_crops,
                              int rotations) {
  const int64_t batch = target_crops.size(0);
  torch::Tensor object = object_crops.select(1, kCropChannels - 1).reshape({batch, rotations, -1});
  torch::Tensor target = target_crops.select(1, kCropChannels - 1).reshape({batch, 1, -1});
  torch::Tensor intersection = (object * target).sum(2);
  torch::Tensor union_area = (object + target - object * target).sum(2).clamp_min(1.0);
  return intersection / union_area;
}

torch::Tensor RotationStreamImpl::forward(const torch::Tensor& object_crops,
                                          const torch::Tensor& target_crops, const torch::Tensor& embedding,
                                          int rotations, const torch::Tensor& mask_guidance) {
  const int64_t batch = target_crops.size(0);
  torch::Tensor target = Film(Run(target_encoder_, target_crops), film_, embedding);  // [B, F, c, c]
  torch::Tensor object = Run(object_encoder_, object_crops);                          // [B·R, F, c, c]
  object = object.view({batch, rotations, -1});
  target = target.view({batch, 1, -1});
  const double scale = 1.0 / std::sqrt(static_cast<double>(target.size(2)));
  torch::Tensor logits = (object * target).sum(2) * scale;  // [B, R]
  if (turn_prior_.is_empty()) return logits;
  logits = logits + turn_prior_->forward(embedding);
  if (mask_guidance.defined()) {
    torch::Tensor overlap = CropMaskOverlap(object_crops, target_crops, rotations);
    logits = logits + mask_weight_ * mask_guidance.to(torch::kFloat).view({batch, 1}) * overlap;
  }
  return logits;
}

GroundingNetworkImpl::GroundingNetworkImpl(const NetworkShape& shape) : shape_(shape) {
  embedding_ = register_module(
      "embedding", nn::Embedding(nn::EmbeddingOptions(shape.vocabulary_size, shape.embedding_dim).padding_idx(0)));
  pick = register_module("pick", FcnStream(kPickInputChannels, shape.channels, shape.embedding_dim));
  place = register_module("place", FcnStream(kPlaceInputChannels, shape.channels, shape.embedding_dim));
  rotation = register_module("rotation", RotationStream(shape.rotation_channels, shape.embedding_dim,
                                                        shape.rotations, shape.rotation_guidance));
}

torch::Tensor GroundingNetworkImpl::Embed(const torch::Tensor& tokens) {
  torch::Tensor vectors = embedding_->forward(tokens);                     // [B, T, E]
  torch::Tensor present = (tokens != 0).to(torch::kFloat).unsqueeze(-1);   // [B, T, 1]
  return (vectors * present).sum(1) / present.sum(1).clamp_min(1.0);
}

}  // namespace exs2d::grounding::learned
