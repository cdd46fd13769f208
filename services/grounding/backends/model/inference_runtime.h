// Where the model backend's networks run: in process (OpenCvDnnRuntime, ONNX through OpenCV's DNN module) or
// on a remote KServe v2 / Triton server (KServeRuntime, gRPC). Models are addressed by role ("detector",
// "segmenter", "pick", "place"); each runtime maps a role to a file or a served model name.
//
// Thread-safety: Infer is const and safe to call concurrently.
//
// Status codes of Infer: INVALID_ARGUMENT for an unknown role; DEADLINE_EXCEEDED when the deadline passes;
// UNAVAILABLE when a remote server cannot be reached; INTERNAL when the model fails or its answer is
// malformed (wrong datatype, size).
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_INFERENCE_RUNTIME_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_INFERENCE_RUNTIME_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "services/grounding/backends/model/tensor.h"

namespace exs2d::grounding {

class InferenceRuntime {
 public:
  virtual ~InferenceRuntime() = default;

  virtual absl::string_view runtime_name() const = 0;  // "onnx" or "kserve".
  // Runs the model of `role` on `inputs` and returns the named `outputs` (in that order).
  virtual absl::StatusOr<std::vector<Tensor>> Infer(absl::string_view role, const std::vector<Tensor>& inputs,
                                                    const std::vector<std::string>& outputs,
                                                    absl::Time deadline) const = 0;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_INFERENCE_RUNTIME_H_
