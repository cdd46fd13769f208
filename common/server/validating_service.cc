#include "common/server/validating_service.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <grpcpp/impl/rpc_service_method.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/method_handler.h>

#include <utility>

#include "absl/strings/str_cat.h"
#include "common/grpc_status/grpc_status.h"

namespace exs2d {
namespace {

// grpc::Service::GetHandler is protected; see authenticated_service.cc for why this access is well-formed.
struct HandlerAccess : grpc::Service {
  static grpc::internal::MethodHandler* Get(grpc::Service* service, int index) {
    grpc::internal::MethodHandler* (grpc::Service::*get_handler)(int) = &HandlerAccess::GetHandler;
    return (service->*get_handler)(index);
  }
};

class ValidatingHandler final : public grpc::internal::MethodHandler {
 public:
  ValidatingHandler(grpc::internal::MethodHandler* inner,
                    std::shared_ptr<const validation::RequestValidator> validator, bool has_request_message)
      : inner_(inner), validator_(std::move(validator)), has_request_message_(has_request_message) {}

  void RunHandler(const HandlerParameter& param) override {
    if (!has_request_message_ || !param.status.ok() || param.request == nullptr) {
      inner_->RunHandler(param);
      return;
    }
    // Generated request types derive (singly) from protobuf::Message, whose destructor is virtual.
    auto* request = static_cast<google::protobuf::Message*>(param.request);
    const absl::Status valid = validator_->Validate(*request);
    if (valid.ok()) {
      inner_->RunHandler(param);
      return;
    }
    // With a non-OK status the generated unary and server-streaming handlers send it without calling the
    // service -- and without destroying the request, which is done here (it lives in the call's arena).
    request->~Message();
    inner_->RunHandler(HandlerParameter(param.call, param.server_context, nullptr, ToGrpcStatus(valid),
                                        param.internal_data, param.call_requester));
  }

  void* Deserialize(grpc_call* call, grpc_byte_buffer* request, grpc::Status* status,
                    void** handler_data) override {
    return inner_->Deserialize(call, request, status, handler_data);
  }

 private:
  grpc::internal::MethodHandler* const inner_;  // owned by the wrapped service
  const std::shared_ptr<const validation::RequestValidator> validator_;
  const bool has_request_message_;
};

grpc::internal::RpcMethod::RpcType MethodType(const google::protobuf::MethodDescriptor& method) {
  if (method.client_streaming() && method.server_streaming())
    return grpc::internal::RpcMethod::BIDI_STREAMING;
  if (method.client_streaming()) return grpc::internal::RpcMethod::CLIENT_STREAMING;
  if (method.server_streaming()) return grpc::internal::RpcMethod::SERVER_STREAMING;
  return grpc::internal::RpcMethod::NORMAL_RPC;
}

}  // namespace

absl::StatusOr<std::unique_ptr<ValidatingService>> ValidatingService::Create(
    grpc::Service* service, absl::string_view full_name,
    std::shared_ptr<const validation::RequestValidator> validator) {
  if (service == nullptr || validator == nullptr) {
    return absl::InvalidArgumentError("validating service: service and validator must be set");
  }
  const google::protobuf::ServiceDescriptor* descriptor =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(std::string(full_name));
  if (descriptor == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("validating service: no generated descriptor for service '", full_name, "'"));
  }
  if (service->has_async_methods() || service->has_callback_methods() || service->has_generic_methods()) {
    return absl::FailedPreconditionError(absl::StrCat("validating service '", full_name,
                                                      "': only fully synchronous services can be wrapped"));
  }
  std::unique_ptr<ValidatingService> wrapper(new ValidatingService());
  for (int i = 0; i < descriptor->method_count(); ++i) {
    const google::protobuf::MethodDescriptor& method = *descriptor->method(i);
    grpc::internal::MethodHandler* inner = HandlerAccess::Get(service, i);
    if (inner == nullptr) {
      return absl::FailedPreconditionError(
          absl::StrCat("validating service '", full_name, "': method ", method.name(), " has no handler"));
    }
    const grpc::internal::RpcMethod::RpcType type = MethodType(method);
    const bool has_request_message =
        type == grpc::internal::RpcMethod::NORMAL_RPC || type == grpc::internal::RpcMethod::SERVER_STREAMING;
    wrapper->method_paths_.push_back(absl::StrCat("/", full_name, "/", method.name()));
    wrapper->AddMethod(new grpc::internal::RpcServiceMethod(
        wrapper->method_paths_.back().c_str(), type, new ValidatingHandler(inner, validator, has_request_message)));
  }
  return wrapper;
}

}  // namespace exs2d
