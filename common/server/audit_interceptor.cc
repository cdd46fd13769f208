#include "common/server/audit_interceptor.h"

#include <grpcpp/security/auth_context.h>
#include <grpcpp/server_context.h>
#include <openssl/sha.h>

#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "spdlog/spdlog.h"

namespace exs2d {
namespace {

using grpc::experimental::InterceptionHookPoints;

std::string TlsIdentity(const grpc::ServerContextBase& context) {
  const std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
  if (auth == nullptr || !auth->IsPeerAuthenticated()) return "tls:none";
  std::vector<std::string> names;
  for (const grpc::string_ref& name : auth->GetPeerIdentity()) names.emplace_back(name.data(), name.size());
  return absl::StrCat("tls:", absl::StrJoin(names, ","));
}

class AuditInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit AuditInterceptor(grpc::experimental::ServerRpcInfo* info) : info_(info) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      std::string token = "token:none";
      if (std::multimap<grpc::string_ref, grpc::string_ref>* metadata = methods->GetRecvInitialMetadata()) {
        auto it = metadata->find("authorization");
        if (it != metadata->end())
          token = TokenFingerprint(absl::string_view(it->second.data(), it->second.size()));
      }
      const grpc::ServerContextBase* context = info_->server_context();
      who_ = absl::StrCat(info_->method(), " from ", context != nullptr ? context->peer() : "?", " by ",
                          context != nullptr ? TlsIdentity(*context) : "tls:none", " ", token);
      spdlog::get("audit")->info("audit: {}: started", who_);
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      spdlog::get("audit")->info("audit: {}: ended {}{}{}", who_,
                                 status.ok() ? "OK" : absl::StrCat("code ", status.error_code()),
                                 status.ok() ? "" : ": ", status.error_message());
    }
    methods->Proceed();
  }

 private:
  grpc::experimental::ServerRpcInfo* info_;
  std::string who_;
};

class AuditInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit AuditInterceptorFactory(std::set<std::string> paths) : paths_(std::move(paths)) {
    if (spdlog::get("audit") == nullptr) {
      // Same sinks and format as the default logger (common/logging), under its own name.
      auto logger = spdlog::default_logger()->clone("audit");
      logger->set_level(spdlog::level::info);
      spdlog::register_logger(logger);
    }
  }

  grpc::experimental::Interceptor* CreateServerInterceptor(grpc::experimental::ServerRpcInfo* info) override {
    if (info->method() == nullptr || paths_.count(info->method()) == 0) return nullptr;
    return new AuditInterceptor(info);
  }

 private:
  const std::set<std::string> paths_;
};

}  // namespace

std::string TokenFingerprint(absl::string_view authorization_value) {
  static constexpr absl::string_view kScheme = "bearer ";
  if (authorization_value.size() <= kScheme.size() ||
      !absl::EqualsIgnoreCase(authorization_value.substr(0, kScheme.size()), kScheme)) {
    return "token:none";
  }
  const absl::string_view token = absl::StripAsciiWhitespace(authorization_value.substr(kScheme.size()));
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(token.data()), token.size(), digest);
  return absl::StrCat("token:sha256:",
                      absl::BytesToHexString(absl::string_view(reinterpret_cast<const char*>(digest), 6)));
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeAuditInterceptorFactory(
    std::set<std::string> audited_paths) {
  return std::make_unique<AuditInterceptorFactory>(std::move(audited_paths));
}

}  // namespace exs2d
