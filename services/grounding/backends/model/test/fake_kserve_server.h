// Test-only fake KServe v2 / Triton server: speaks the real inference.GRPCInferenceService protocol on
// 127.0.0.1:<free port>, answers ModelInfer by running the tiny test models through OpenCV DNN (so its answers
// are the in-process runtime's), and records what it was sent so tests can check the client's wire format.
// Knobs make it not ready, declare the wrong metadata, or break an output's contract.
//
// Thread-safety: all methods are thread-safe.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TEST_FAKE_KSERVE_SERVER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TEST_FAKE_KSERVE_SERVER_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/server.h>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "inference/grpc_service.grpc.pb.h"
#include "services/grounding/backends/model/opencv_dnn_runtime.h"

namespace exs2d::grounding::testing {

struct RecordedInput {
  std::string name;
  std::string datatype;
  std::vector<int64_t> shape;
  size_t raw_bytes = 0;
  float first_value = 0.0f;
};

struct RecordedInfer {
  std::string model_name;
  std::vector<RecordedInput> inputs;
  std::vector<std::string> requested_outputs;
  int raw_input_contents = 0;
};

class FakeKServeServer final : public inference::GRPCInferenceService::Service {
 public:
  // `served`: served model name -> role; `runtime` runs the roles.
  static std::unique_ptr<FakeKServeServer> Start(std::map<std::string, std::string> served,
                                                 std::unique_ptr<OpenCvDnnRuntime> runtime);
  ~FakeKServeServer() override;

  std::string address() const { return address_; }
  void Shutdown();

  void set_ready(bool ready);
  // Metadata of `served_name` declares these input names instead of the runtime's.
  void set_declared_inputs(const std::string& served_name, std::vector<std::string> inputs);
  // Outputs of this served model come back with their last dimension cut by one (a contract break).
  void set_truncate_outputs(const std::string& served_name);
  // Answer with typed fp32_contents instead of raw_output_contents.
  void set_typed_outputs(bool typed);
  std::vector<RecordedInfer> infers() const;

  grpc::Status ServerLive(grpc::ServerContext*, const inference::ServerLiveRequest*,
                          inference::ServerLiveResponse*) override;
  grpc::Status ServerReady(grpc::ServerContext*, const inference::ServerReadyRequest*,
                           inference::ServerReadyResponse*) override;
  grpc::Status ModelReady(grpc::ServerContext*, const inference::ModelReadyRequest*,
                          inference::ModelReadyResponse*) override;
  grpc::Status ModelMetadata(grpc::ServerContext*, const inference::ModelMetadataRequest*,
                             inference::ModelMetadataResponse*) override;
  grpc::Status ModelInfer(grpc::ServerContext*, const inference::ModelInferRequest*,
                          inference::ModelInferResponse*) override;

 private:
  FakeKServeServer(std::map<std::string, std::string> served, std::unique_ptr<OpenCvDnnRuntime> runtime)
      : served_(std::move(served)), runtime_(std::move(runtime)) {}

  const std::map<std::string, std::string> served_;
  std::unique_ptr<OpenCvDnnRuntime> runtime_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;

  mutable absl::Mutex mutex_;
  bool ready_ ABSL_GUARDED_BY(mutex_) = true;
  bool typed_ ABSL_GUARDED_BY(mutex_) = false;
  std::map<std::string, std::vector<std::string>> declared_ ABSL_GUARDED_BY(mutex_);
  std::string truncate_ ABSL_GUARDED_BY(mutex_);
  std::vector<RecordedInfer> infers_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::grounding::testing

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TEST_FAKE_KSERVE_SERVER_H_
