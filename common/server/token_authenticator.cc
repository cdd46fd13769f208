#include "common/server/token_authenticator.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace exs2d {
namespace {

// Compares every byte of equal-length inputs, so the time does not reveal where a guess went wrong.
bool ConstantTimeEquals(absl::string_view a, absl::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

absl::StatusOr<std::unique_ptr<TokenAuthenticator>> TokenAuthenticator::FromFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    return absl::InvalidArgumentError(
        absl::StrCat("auth token file '", path, "': cannot read: ", std::strerror(errno)));
  }
  std::stringstream contents;
  contents << file.rdbuf();
  std::vector<std::string> tokens;
  for (absl::string_view line : absl::StrSplit(contents.str(), '\n')) {
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || absl::StartsWith(line, "#")) continue;
    tokens.emplace_back(line);
  }
  if (tokens.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("auth token file '", path, "': holds no token"));
  }
  return FromTokens(std::move(tokens));
}

absl::StatusOr<std::unique_ptr<TokenAuthenticator>> TokenAuthenticator::FromTokens(
    std::vector<std::string> tokens) {
  if (tokens.empty()) return absl::InvalidArgumentError("auth tokens: at least one token is needed");
  for (size_t i = 0; i < tokens.size(); ++i) {
    if (tokens[i].empty()) return absl::InvalidArgumentError("auth tokens: a token is empty");
    // The shipped example secrets (deploy/k8s/base/secrets/*.placeholder) are public: never accept them.
    for (absl::string_view marker : {"placeholder", "replace-me", "replace_me", "changeme", "change-me"}) {
      if (absl::StrContains(absl::AsciiStrToLower(tokens[i]), marker)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "auth tokens: token ", i + 1, " is a placeholder (contains '", marker,
            "'); generate a real one, e.g. `openssl rand -hex 32`, and put it in the token file"));
      }
    }
  }
  return std::unique_ptr<TokenAuthenticator>(new TokenAuthenticator(std::move(tokens)));
}

bool TokenAuthenticator::IsAuthorizedHeader(absl::string_view value) const {
  static constexpr absl::string_view kScheme = "bearer ";
  if (value.size() <= kScheme.size() || !absl::EqualsIgnoreCase(value.substr(0, kScheme.size()), kScheme)) {
    return false;
  }
  return Knows(absl::StripAsciiWhitespace(value.substr(kScheme.size())));
}

bool TokenAuthenticator::Knows(absl::string_view presented) const {
  bool match = false;
  for (const std::string& token : tokens_) match |= ConstantTimeEquals(presented, token);
  return match;
}

bool TokenAuthenticator::IsAuthorizedHttpHeader(absl::string_view value) const {
  static constexpr absl::string_view kBasic = "basic ";
  if (value.size() <= kBasic.size() || !absl::EqualsIgnoreCase(value.substr(0, kBasic.size()), kBasic)) {
    return IsAuthorizedHeader(value);
  }
  std::string credentials;
  if (!absl::Base64Unescape(absl::StripAsciiWhitespace(value.substr(kBasic.size())), &credentials))
    return false;
  const size_t colon = credentials.find(':');
  if (colon == std::string::npos) return false;
  return Knows(absl::string_view(credentials).substr(colon + 1));
}

bool TokenAuthenticator::IsAuthorized(
    const std::multimap<grpc::string_ref, grpc::string_ref>& client_metadata) const {
  auto range = client_metadata.equal_range("authorization");
  for (auto it = range.first; it != range.second; ++it) {
    if (IsAuthorizedHeader(absl::string_view(it->second.data(), it->second.size()))) return true;
  }
  return false;
}

}  // namespace exs2d
