// libFuzzer target: a KServe v2 / Triton server's ModelInferResponse from the wire (any bytes parsed as the
// message), decoded as the model backend decodes an answer: DecodeModelInferResponse for the outputs
// "logits" and "masks". Checks: no crash; every tensor it accepts is FP32 with exactly as many values as its
// shape's product, all dimensions non-negative.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "inference/grpc_service.pb.h"
#include "services/grounding/backends/model/kserve_runtime.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  inference::ModelInferResponse response;
  if (!response.ParseFromArray(data, static_cast<int>(size))) return 0;
  static const std::vector<std::string> kOutputs = {"logits", "masks"};
  absl::StatusOr<std::vector<exs2d::grounding::Tensor>> decoded =
      exs2d::grounding::DecodeModelInferResponse(response, "detector", "owlvit", kOutputs, "fuzz:8001");
  if (!decoded.ok()) return 0;
  if (decoded->size() != kOutputs.size()) std::abort();
  for (const exs2d::grounding::Tensor& tensor : *decoded) {
    for (int64_t d : tensor.shape) {
      if (d < 0) std::abort();
    }
    if (tensor.size() < 0 || static_cast<int64_t>(tensor.values.size()) != tensor.size()) std::abort();
  }
  return 0;
}
