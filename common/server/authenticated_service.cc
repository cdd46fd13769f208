#include "common/server/authenticated_service.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <grpcpp/impl/rpc_service_method.h>
#include <grpcpp/security/auth_context.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/method_handler.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "spdlog/spdlog.h"

namespace exs2d {
namespace {

// grpc::Service::GetHandler is protected. Naming it through a derived class yields a pointer to member of
// grpc::Service, which may be applied to any service object (the standard's protected-access rule for
// pointers to members).
struct HandlerAccess : grpc::Service {
  static grpc::internal::MethodHandler* Get(grpc::Service* service, int index) {
    grpc::internal::MethodHandler* (grpc::Service::*get_handler)(int) = &HandlerAccess::GetHandler;
    return (service->*get_handler)(index);
  }
};

// The names a verified client certificate carries: its subject CN and its DNS / URI subjectAltNames (gRPC's
// x509 auth-context properties). Empty without mutual TLS.
std::vector<std::string> ClientCertificateNames(const grpc::ServerContextBase& context) {
  std::vector<std::string> names;
  const std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
  if (auth == nullptr) return names;
  for (const char* property : {"x509_common_name", "x509_subject_alternative_name"}) {
    for (const grpc::string_ref& value : auth->FindPropertyValues(property)) {
      names.emplace_back(value.data(), value.size());
    }
  }
  return names;
}

class CallerCheckingHandler final : public grpc::internal::MethodHandler {
 public:
  CallerCheckingHandler(grpc::internal::MethodHandler* inner, std::shared_ptr<const TokenAuthenticator> auth,
                        std::set<std::string> allowed_names, bool open, bool has_request_message,
                        std::string path, std::shared_ptr<PeerRateLimiter> limiter)
      : inner_(inner),
        auth_(std::move(auth)),
        allowed_names_(std::move(allowed_names)),
        open_(open),
        has_request_message_(has_request_message),
        path_(std::move(path)),
        limiter_(std::move(limiter)),
        denied_("missing or invalid bearer token (metadata 'authorization: Bearer <token>')"),
        forbidden_(
            "the client certificate does not name a caller this service allows "
            "(server.tls.allowed_client_names)"),
        throttled_("too many unauthenticated calls from this address; retry later") {}

  void RunHandler(const HandlerParameter& param) override {
    if (open_) {
      inner_->RunHandler(param);
      return;
    }
    const char* refusal = nullptr;
    std::string caller;
    if (!allowed_names_.empty()) {
      const std::vector<std::string> names = ClientCertificateNames(*param.server_context);
      const bool allowed = std::any_of(names.begin(), names.end(),
                                       [&](const std::string& n) { return allowed_names_.count(n) > 0; });
      if (!allowed) {
        refusal = "certificate";
        caller = names.empty() ? std::string("no client certificate") : absl::StrJoin(names, ",");
      }
    }
    if (refusal == nullptr && auth_ != nullptr &&
        !auth_->IsAuthorized(param.server_context->client_metadata())) {
      refusal = "token";
    }
    if (refusal == nullptr) {
      inner_->RunHandler(param);
      return;
    }
    // The inner handler destroys the request it deserialized only when it runs; do it for it. Generated
    // request types derive (singly) from protobuf::Message, whose destructor is virtual.
    if (has_request_message_ && param.request != nullptr) {
      static_cast<google::protobuf::Message*>(param.request)->~Message();
    }
    const std::string peer = param.server_context->peer();
    PeerRateLimiter::Decision decision;
    if (limiter_ != nullptr) decision = limiter_->Take(peer);
    if (limiter_ == nullptr || decision.log) {
      if (caller.empty()) {
        spdlog::warn("refused unauthenticated call to {} from {} ({} refused from this address so far{})",
                     path_, peer, decision.refused_total, decision.allowed ? "" : "; rate-limited");
      } else {
        spdlog::warn(
            "refused call to {} from {}: client certificate [{}] is not allowed ({} refused from this "
            "address so "
            "far{})",
            path_, peer, caller, decision.refused_total, decision.allowed ? "" : "; rate-limited");
      }
    }
    if (!decision.allowed) {
      throttled_.RunHandler(param);
    } else if (caller.empty()) {
      denied_.RunHandler(param);
    } else {
      forbidden_.RunHandler(param);
    }
  }

  void* Deserialize(grpc_call* call, grpc_byte_buffer* request, grpc::Status* status,
                    void** handler_data) override {
    return inner_->Deserialize(call, request, status, handler_data);
  }

 private:
  grpc::internal::MethodHandler* const inner_;  // owned by the wrapped service
  const std::shared_ptr<const TokenAuthenticator> auth_;  // null: no token check
  const std::set<std::string> allowed_names_;             // empty: no certificate-name check
  const bool open_;
  const bool has_request_message_;
  const std::string path_;
  const std::shared_ptr<PeerRateLimiter> limiter_;  // null: refusals not rate-limited
  grpc::internal::ErrorMethodHandler<grpc::StatusCode::UNAUTHENTICATED> denied_;
  grpc::internal::ErrorMethodHandler<grpc::StatusCode::PERMISSION_DENIED> forbidden_;
  grpc::internal::ErrorMethodHandler<grpc::StatusCode::RESOURCE_EXHAUSTED> throttled_;
};

grpc::internal::RpcMethod::RpcType MethodType(const google::protobuf::MethodDescriptor& method) {
  if (method.client_streaming() && method.server_streaming())
    return grpc::internal::RpcMethod::BIDI_STREAMING;
  if (method.client_streaming()) return grpc::internal::RpcMethod::CLIENT_STREAMING;
  if (method.server_streaming()) return grpc::internal::RpcMethod::SERVER_STREAMING;
  return grpc::internal::RpcMethod::NORMAL_RPC;
}

}  // namespace

absl::StatusOr<std::unique_ptr<AuthenticatedService>> AuthenticatedService::Create(
    grpc::Service* service, absl::string_view full_name,
    std::shared_ptr<const TokenAuthenticator> authenticator, const std::set<std::string>& open_methods,
    std::shared_ptr<PeerRateLimiter> refused_limiter, const std::set<std::string>& allowed_client_names) {
  if (service == nullptr || (authenticator == nullptr && allowed_client_names.empty())) {
    return absl::InvalidArgumentError(
        "authenticated service: a service and a token authenticator or allowed client names must be set");
  }
  const google::protobuf::ServiceDescriptor* descriptor =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(std::string(full_name));
  if (descriptor == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("authenticated service: no generated descriptor for service '", full_name, "'"));
  }
  if (service->has_async_methods() || service->has_callback_methods() || service->has_generic_methods()) {
    return absl::FailedPreconditionError(absl::StrCat("authenticated service '", full_name,
                                                      "': only fully synchronous services can be wrapped"));
  }
  for (const std::string& name : open_methods) {
    if (descriptor->FindMethodByName(name) == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("authenticated service '", full_name, "': open method '", name, "' does not exist"));
    }
  }
  std::unique_ptr<AuthenticatedService> wrapper(new AuthenticatedService());
  for (int i = 0; i < descriptor->method_count(); ++i) {
    const google::protobuf::MethodDescriptor& method = *descriptor->method(i);
    grpc::internal::MethodHandler* inner = HandlerAccess::Get(service, i);
    if (inner == nullptr) {
      return absl::FailedPreconditionError(
          absl::StrCat("authenticated service '", full_name, "': method ", method.name(), " has no handler"));
    }
    const grpc::internal::RpcMethod::RpcType type = MethodType(method);
    const bool has_request_message =
        type == grpc::internal::RpcMethod::NORMAL_RPC || type == grpc::internal::RpcMethod::SERVER_STREAMING;
    wrapper->method_paths_.push_back(absl::StrCat("/", full_name, "/", method.name()));
    wrapper->AddMethod(new grpc::internal::RpcServiceMethod(
        wrapper->method_paths_.back().c_str(), type,
        new CallerCheckingHandler(inner, authenticator, allowed_client_names,
                                  open_methods.count(method.name()) > 0, has_request_message,
                                  wrapper->method_paths_.back(), refused_limiter)));
  }
  return wrapper;
}

}  // namespace exs2d
