// Remote inference on a KServe v2 / Triton server over gRPC (inference.GRPCInferenceService, the subset in
// proto/inference/grpc_service.proto). Tensors travel as raw_input_contents / raw_output_contents
// (little-endian FP32, row-major); typed fp32_contents answers are accepted too.
//
// WaitUntilReady polls ServerReady and ModelReady of every model until all are ready or the deadline passes,
// then checks each model's metadata against the tensor contract's input names (FAILED_PRECONDITION naming the
// model and what the server declared when they differ).
//
// Thread-safety: Infer is safe concurrently (one gRPC channel, a stub per call is not needed: stubs are
// thread-safe). Status codes: inference_runtime.h; gRPC errors keep their code (UNAVAILABLE when the server
// is down) with the server and model named.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_KSERVE_RUNTIME_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_KSERVE_RUNTIME_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/channel.h>

#include "absl/time/time.h"
#include "inference/grpc_service.grpc.pb.h"
#include "services/grounding/backends/model/inference_runtime.h"

namespace exs2d::grounding {

struct KServeOptions {
  std::string target;                           // "host:port".
  std::map<std::string, std::string> models;    // Role -> served model name.
  // Role -> input names the contract needs (checked against ModelMetadata).
  std::map<std::string, std::vector<std::string>> required_inputs;
  std::string model_version;                    // "" = the server's choice.
  absl::Duration call_timeout = absl::Seconds(10);
};

// Reads the tensors named `outputs` (in that order) from a ModelInferResponse of model `model_name` (role
// `role`) served at `target`: FP32 only, raw_output_contents (little-endian) or typed fp32_contents, the
// value count equal to the product of the shape. The response is untrusted input: any other content is
// INTERNAL naming the role and the output ("broke its tensor contract"), never a crash. Public for tests and
// the kserve_response fuzz target.
absl::StatusOr<std::vector<Tensor>> DecodeModelInferResponse(const inference::ModelInferResponse& response,
                                                             absl::string_view role,
                                                             absl::string_view model_name,
                                                             const std::vector<std::string>& outputs,
                                                             absl::string_view target);

class KServeRuntime final : public InferenceRuntime {
 public:
  // INVALID_ARGUMENT for an empty target or model name. Does not contact the server.
  static absl::StatusOr<std::unique_ptr<KServeRuntime>> Create(KServeOptions options);

  // UNAVAILABLE if the server or a model is not ready by `deadline`; FAILED_PRECONDITION on a contract mismatch.
  absl::Status WaitUntilReady(absl::Time deadline) const;

  absl::string_view runtime_name() const override { return "kserve"; }
  absl::StatusOr<std::vector<Tensor>> Infer(absl::string_view role, const std::vector<Tensor>& inputs,
                                            const std::vector<std::string>& outputs,
                                            absl::Time deadline) const override;

 private:
  KServeRuntime(KServeOptions options, std::shared_ptr<grpc::Channel> channel);
  absl::Status CheckReadyOnce(absl::Time deadline) const;

  KServeOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<inference::GRPCInferenceService::Stub> stub_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_KSERVE_RUNTIME_H_
