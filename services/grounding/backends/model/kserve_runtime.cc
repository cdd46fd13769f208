#include "services/grounding/backends/model/kserve_runtime.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include <grpcpp/client_context.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/grpc_status/grpc_status.h"

namespace exs2d::grounding {
namespace {

constexpr char kFp32[] = "FP32";
// Big enough for a 36 x 320 x 160 FP32 place map (7.4 MB) with room to spare.
constexpr int kMaxMessageBytes = 64 * 1024 * 1024;

void SetDeadline(grpc::ClientContext* context, absl::Time deadline, absl::Duration timeout) {
  context->set_deadline(absl::ToChronoTime(std::min(deadline, absl::Now() + timeout)));
}

absl::Status Remote(const grpc::Status& status, absl::string_view what, absl::string_view target) {
  const absl::Status s = FromGrpcStatus(status);
  return absl::Status(s.code(), absl::StrCat("model server ", target, ": ", what, ": ", s.message()));
}

}  // namespace

absl::StatusOr<std::vector<Tensor>> DecodeModelInferResponse(const inference::ModelInferResponse& response,
                                                             absl::string_view role,
                                                             absl::string_view model_name,
                                                             const std::vector<std::string>& outputs,
                                                             absl::string_view target) {
  const bool raw = response.raw_output_contents_size() > 0;
  if (raw && response.raw_output_contents_size() != response.outputs_size()) {
    return absl::InternalError(absl::StrCat("model server ", target, ": ", model_name, " returned ",
                                            response.outputs_size(), " outputs but ",
                                            response.raw_output_contents_size(), " raw contents"));
  }
  std::vector<Tensor> result;
  for (const std::string& name : outputs) {
    int index = -1;
    for (int i = 0; i < response.outputs_size(); ++i) {
      if (response.outputs(i).name() == name) index = i;
    }
    if (index < 0) {
      return absl::InternalError(
          absl::StrCat("model ", role, " broke its tensor contract: no output ", name));
    }
    const auto& out = response.outputs(index);
    if (out.datatype() != kFp32) {
      return absl::InternalError(absl::StrCat("model ", role, " broke its tensor contract: output ", name,
                                              " is ", out.datatype(), ", expected FP32"));
    }
    Tensor t;
    t.name = name;
    t.shape.assign(out.shape().begin(), out.shape().end());
    if (raw) {
      const std::string& bytes = response.raw_output_contents(index);
      if (bytes.size() % sizeof(float) != 0) {
        return absl::InternalError(
            absl::StrCat("model ", role, ": output ", name, " has a partial FP32 value"));
      }
      t.values.resize(bytes.size() / sizeof(float));
      // No copy of nothing: an empty vector's data() may be null, which memcpy must not get (found by
      // fuzzing).
      if (!bytes.empty()) std::memcpy(t.values.data(), bytes.data(), bytes.size());
    } else {
      t.values.assign(out.contents().fp32_contents().begin(), out.contents().fp32_contents().end());
    }
    if (static_cast<int64_t>(t.values.size()) != t.size()) {
      return absl::InternalError(absl::StrCat("model ", role, " broke its tensor contract: output ", name,
                                              " has shape ", t.ShapeString(), " but ", t.values.size(),
                                              " values"));
    }
    result.push_back(std::move(t));
  }
  return result;
}

absl::StatusOr<std::unique_ptr<KServeRuntime>> KServeRuntime::Create(KServeOptions options) {
  if (options.target.empty()) return absl::InvalidArgumentError("model.kserve.target: required");
  for (const auto& [role, name] : options.models) {
    if (name.empty()) return absl::InvalidArgumentError(absl::StrCat("model.", role, ".served_name: required"));
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  auto channel = grpc::CreateCustomChannel(options.target, grpc::InsecureChannelCredentials(), args);
  return std::unique_ptr<KServeRuntime>(new KServeRuntime(std::move(options), std::move(channel)));
}

KServeRuntime::KServeRuntime(KServeOptions options, std::shared_ptr<grpc::Channel> channel)
    : options_(std::move(options)),
      channel_(std::move(channel)),
      stub_(inference::GRPCInferenceService::NewStub(channel_)) {}

absl::Status KServeRuntime::CheckReadyOnce(absl::Time deadline) const {
  {
    grpc::ClientContext context;
    SetDeadline(&context, deadline, options_.call_timeout);
    inference::ServerReadyResponse ready;
    grpc::Status status = stub_->ServerReady(&context, inference::ServerReadyRequest(), &ready);
    if (!status.ok()) return Remote(status, "ServerReady", options_.target);
    if (!ready.ready()) return absl::UnavailableError(absl::StrCat("model server ", options_.target, " is not ready"));
  }
  for (const auto& [role, name] : options_.models) {
    grpc::ClientContext context;
    SetDeadline(&context, deadline, options_.call_timeout);
    inference::ModelReadyRequest request;
    request.set_name(name);
    request.set_version(options_.model_version);
    inference::ModelReadyResponse ready;
    grpc::Status status = stub_->ModelReady(&context, request, &ready);
    if (!status.ok()) return Remote(status, absl::StrCat("ModelReady ", name), options_.target);
    if (!ready.ready()) {
      return absl::UnavailableError(absl::StrCat("model server ", options_.target, ": model ", name, " is not ready"));
    }
  }
  return absl::OkStatus();
}

absl::Status KServeRuntime::WaitUntilReady(absl::Time deadline) const {
  absl::Status last;
  absl::Duration backoff = absl::Milliseconds(50);
  while (true) {
    last = CheckReadyOnce(deadline);
    if (last.ok()) break;
    if (absl::Now() + backoff > deadline) {
      return absl::UnavailableError(absl::StrCat("model server not ready in time: ", last.message()));
    }
    absl::SleepFor(backoff);  // Start-up polling, not test synchronization.
    backoff = std::min(backoff * 2, absl::Seconds(1));
  }
  for (const auto& [role, name] : options_.models) {
    auto required = options_.required_inputs.find(role);
    if (required == options_.required_inputs.end()) continue;
    grpc::ClientContext context;
    SetDeadline(&context, deadline, options_.call_timeout);
    inference::ModelMetadataRequest request;
    request.set_name(name);
    request.set_version(options_.model_version);
    inference::ModelMetadataResponse metadata;
    grpc::Status status = stub_->ModelMetadata(&context, request, &metadata);
    if (!status.ok()) return Remote(status, absl::StrCat("ModelMetadata ", name), options_.target);
    std::vector<std::string> declared;
    for (const auto& input : metadata.inputs()) declared.push_back(input.name());
    for (const std::string& input : required->second) {
      if (std::find(declared.begin(), declared.end(), input) == declared.end()) {
        return absl::FailedPreconditionError(absl::StrCat(
            "model server ", options_.target, ": model ", name, " (", role, ") declares inputs [",
            absl::StrJoin(declared, ", "), "] but the tensor contract needs ", input));
      }
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Tensor>> KServeRuntime::Infer(absl::string_view role, const std::vector<Tensor>& inputs,
                                                         const std::vector<std::string>& outputs,
                                                         absl::Time deadline) const {
  auto model = options_.models.find(std::string(role));
  if (model == options_.models.end()) return absl::InvalidArgumentError(absl::StrCat("no model for role ", role));
  if (absl::Now() >= deadline) return absl::DeadlineExceededError(absl::StrCat("deadline passed before ", role));
  inference::ModelInferRequest request;
  request.set_model_name(model->second);
  request.set_model_version(options_.model_version);
  for (const Tensor& input : inputs) {
    auto* tensor = request.add_inputs();
    tensor->set_name(input.name);
    tensor->set_datatype(kFp32);
    for (int64_t d : input.shape) tensor->add_shape(d);
    request.add_raw_input_contents(
        std::string(reinterpret_cast<const char*>(input.values.data()), input.values.size() * sizeof(float)));
  }
  for (const std::string& name : outputs) request.add_outputs()->set_name(name);

  grpc::ClientContext context;
  SetDeadline(&context, deadline, options_.call_timeout);
  inference::ModelInferResponse response;
  grpc::Status status = stub_->ModelInfer(&context, request, &response);
  if (!status.ok()) return Remote(status, absl::StrCat("ModelInfer ", model->second), options_.target);

  return DecodeModelInferResponse(response, role, model->second, outputs, options_.target);
}

}  // namespace exs2d::grounding
