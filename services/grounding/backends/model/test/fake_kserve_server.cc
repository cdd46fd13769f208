#include "services/grounding/backends/model/test/fake_kserve_server.h"

#include <cstring>
#include <utility>

#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>

#include "absl/strings/str_cat.h"

namespace exs2d::grounding::testing {
namespace {

const std::map<std::string, std::vector<std::string>>& ContractInputs() {
  static const auto* inputs = new std::map<std::string, std::vector<std::string>>{
      {"detector", {"pixel_values"}},
      {"segmenter", {"image", "box"}},
      {"pick", {"rgbd"}},
      {"place", {"rgbd", "pick_px"}}};
  return *inputs;
}

}  // namespace

std::unique_ptr<FakeKServeServer> FakeKServeServer::Start(std::map<std::string, std::string> served,
                                                          std::unique_ptr<OpenCvDnnRuntime> runtime) {
  std::unique_ptr<FakeKServeServer> fake(new FakeKServeServer(std::move(served), std::move(runtime)));
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.SetMaxReceiveMessageSize(64 << 20);
  builder.SetMaxSendMessageSize(64 << 20);
  builder.RegisterService(fake.get());
  fake->server_ = builder.BuildAndStart();
  if (fake->server_ == nullptr || port == 0) return nullptr;
  fake->address_ = absl::StrCat("127.0.0.1:", port);
  return fake;
}

FakeKServeServer::~FakeKServeServer() { Shutdown(); }

void FakeKServeServer::Shutdown() {
  if (server_ != nullptr) {
    server_->Shutdown(std::chrono::system_clock::now());
    server_->Wait();
    server_.reset();
  }
}

void FakeKServeServer::set_ready(bool ready) {
  absl::MutexLock lock(&mutex_);
  ready_ = ready;
}

void FakeKServeServer::set_declared_inputs(const std::string& served_name, std::vector<std::string> inputs) {
  absl::MutexLock lock(&mutex_);
  declared_[served_name] = std::move(inputs);
}

void FakeKServeServer::set_truncate_outputs(const std::string& served_name) {
  absl::MutexLock lock(&mutex_);
  truncate_ = served_name;
}

void FakeKServeServer::set_typed_outputs(bool typed) {
  absl::MutexLock lock(&mutex_);
  typed_ = typed;
}

std::vector<RecordedInfer> FakeKServeServer::infers() const {
  absl::MutexLock lock(&mutex_);
  return infers_;
}

grpc::Status FakeKServeServer::ServerLive(grpc::ServerContext*, const inference::ServerLiveRequest*,
                                          inference::ServerLiveResponse* response) {
  response->set_live(true);
  return grpc::Status::OK;
}

grpc::Status FakeKServeServer::ServerReady(grpc::ServerContext*, const inference::ServerReadyRequest*,
                                           inference::ServerReadyResponse* response) {
  absl::MutexLock lock(&mutex_);
  response->set_ready(ready_);
  return grpc::Status::OK;
}

grpc::Status FakeKServeServer::ModelReady(grpc::ServerContext*, const inference::ModelReadyRequest* request,
                                          inference::ModelReadyResponse* response) {
  absl::MutexLock lock(&mutex_);
  response->set_ready(ready_ && served_.count(request->name()) > 0);
  return grpc::Status::OK;
}

grpc::Status FakeKServeServer::ModelMetadata(grpc::ServerContext*, const inference::ModelMetadataRequest* request,
                                             inference::ModelMetadataResponse* response) {
  auto model = served_.find(request->name());
  if (model == served_.end()) return grpc::Status(grpc::StatusCode::NOT_FOUND, "unknown model");
  response->set_name(request->name());
  response->set_platform("onnxruntime_onnx");
  absl::MutexLock lock(&mutex_);
  auto declared = declared_.find(request->name());
  const std::vector<std::string>& inputs =
      declared != declared_.end() ? declared->second : ContractInputs().at(model->second);
  for (const std::string& name : inputs) {
    auto* input = response->add_inputs();
    input->set_name(name);
    input->set_datatype("FP32");
  }
  return grpc::Status::OK;
}

grpc::Status FakeKServeServer::ModelInfer(grpc::ServerContext*, const inference::ModelInferRequest* request,
                                          inference::ModelInferResponse* response) {
  RecordedInfer record;
  record.model_name = request->model_name();
  record.raw_input_contents = request->raw_input_contents_size();
  std::vector<Tensor> inputs;
  for (int i = 0; i < request->inputs_size(); ++i) {
    const auto& in = request->inputs(i);
    RecordedInput r;
    r.name = in.name();
    r.datatype = in.datatype();
    r.shape.assign(in.shape().begin(), in.shape().end());
    Tensor t;
    t.name = in.name();
    t.shape = r.shape;
    if (i < request->raw_input_contents_size()) {
      const std::string& bytes = request->raw_input_contents(i);
      r.raw_bytes = bytes.size();
      t.values.resize(bytes.size() / sizeof(float));
      std::memcpy(t.values.data(), bytes.data(), t.values.size() * sizeof(float));
      if (!t.values.empty()) r.first_value = t.values[0];
    }
    record.inputs.push_back(std::move(r));
    inputs.push_back(std::move(t));
  }
  std::vector<std::string> outputs;
  for (const auto& out : request->outputs()) outputs.push_back(out.name());
  record.requested_outputs = outputs;
  bool typed = false;
  bool truncate = false;
  {
    absl::MutexLock lock(&mutex_);
    infers_.push_back(record);
    typed = typed_;
    truncate = truncate_ == request->model_name();
  }
  auto model = served_.find(request->model_name());
  if (model == served_.end()) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, absl::StrCat("unknown model ", request->model_name()));
  }
  for (const Tensor& t : inputs) {
    if (t.values.size() != static_cast<size_t>(t.size())) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, absl::StrCat("input ", t.name, " has the wrong size"));
    }
  }
  absl::StatusOr<std::vector<Tensor>> result = runtime_->Infer(model->second, inputs, outputs, absl::InfiniteFuture());
  if (!result.ok()) return grpc::Status(grpc::StatusCode::INTERNAL, std::string(result.status().message()));
  response->set_model_name(request->model_name());
  for (Tensor& t : *result) {
    if (truncate && !t.shape.empty()) {
      t.shape.back() -= 1;
      t.values.resize(t.size());
    }
    auto* out = response->add_outputs();
    out->set_name(t.name);
    out->set_datatype("FP32");
    for (int64_t d : t.shape) out->add_shape(d);
    if (typed) {
      for (float v : t.values) out->mutable_contents()->add_fp32_contents(v);
    } else {
      response->add_raw_output_contents(
          std::string(reinterpret_cast<const char*>(t.values.data()), t.values.size() * sizeof(float)));
    }
  }
  return grpc::Status::OK;
}

}  // namespace exs2d::grounding::testing
