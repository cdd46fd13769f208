// Bearer-token check for incoming calls: a call is authenticated when its metadata carries
// `authorization: Bearer <token>` with one of the configured tokens (docs/architecture.md §9).
//
// Token file format: one token per line; surrounding whitespace is trimmed; empty lines and lines starting
// with '#' are skipped. Tokens are read once at start-up (rotate by restarting the pod; k8s rolls them).
// Comparison takes the same time whatever the position of the first differing byte.
//
// Thread-safety: immutable after Create; IsAuthorized is safe to call concurrently.
#ifndef EXS2D_COMMON_SERVER_TOKEN_AUTHENTICATOR_H_
#define EXS2D_COMMON_SERVER_TOKEN_AUTHENTICATOR_H_

#include <grpcpp/support/string_ref.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d {

class TokenAuthenticator final {
 public:
  // INVALID_ARGUMENT if the file cannot be read or holds no token.
  static absl::StatusOr<std::unique_ptr<TokenAuthenticator>> FromFile(const std::string& path);
  // INVALID_ARGUMENT if `tokens` is empty, holds an empty token or a placeholder (a token containing
  // "placeholder", "replace-me", "changeme", ...: the shipped example secrets are public).
  static absl::StatusOr<std::unique_ptr<TokenAuthenticator>> FromTokens(std::vector<std::string> tokens);

  // True when `authorization` metadata is "Bearer <t>" (scheme case-insensitive) with a known t.
  bool IsAuthorized(const std::multimap<grpc::string_ref, grpc::string_ref>& client_metadata) const;
  bool IsAuthorizedHeader(absl::string_view authorization_value) const;
  // An HTTP Authorization header (the metrics port and the console): "Bearer <t>", or "Basic <base64 of
  // user:t>" with any user name (what a browser sends after its login prompt, and Prometheus' basic_auth).
  bool IsAuthorizedHttpHeader(absl::string_view authorization_value) const;

 private:
  explicit TokenAuthenticator(std::vector<std::string> tokens) : tokens_(std::move(tokens)) {}
  // True when `presented` is one of the tokens (every token compared, in constant time each).
  bool Knows(absl::string_view presented) const;

  std::vector<std::string> tokens_;
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_TOKEN_AUTHENTICATOR_H_
