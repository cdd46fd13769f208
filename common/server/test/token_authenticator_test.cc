#include "common/server/token_authenticator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>

#include "absl/strings/escaping.h"
#include "common/server/test/test_certificates.h"

namespace exs2d {
namespace {

using ::testing::HasSubstr;

TEST(TokenAuthenticatorTest, AcceptsOnlyBearerWithAKnownToken) {
  auto auth = TokenAuthenticator::FromTokens({"alpha", "beta"});
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_TRUE((*auth)->IsAuthorizedHeader("Bearer alpha"));
  EXPECT_TRUE((*auth)->IsAuthorizedHeader("BEARER beta"));
  EXPECT_FALSE((*auth)->IsAuthorizedHeader("Bearer alph"));
  EXPECT_FALSE((*auth)->IsAuthorizedHeader("Bearer alphaa"));
  EXPECT_FALSE((*auth)->IsAuthorizedHeader("alpha"));
  EXPECT_FALSE((*auth)->IsAuthorizedHeader("Bearer "));
  EXPECT_FALSE((*auth)->IsAuthorizedHeader(""));
}

TEST(TokenAuthenticatorTest, AnHttpHeaderMayBeBearerOrBasicWithTheTokenAsPassword) {
  auto auth = TokenAuthenticator::FromTokens({"alpha"});
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_TRUE((*auth)->IsAuthorizedHttpHeader("Bearer alpha"));
  EXPECT_TRUE((*auth)->IsAuthorizedHttpHeader("Basic " + absl::Base64Escape("anyone:alpha")));
  EXPECT_TRUE((*auth)->IsAuthorizedHttpHeader("basic " + absl::Base64Escape(":alpha")));
  // A colon in the token stays in it: only the first one ends the user name.
  auto colon = TokenAuthenticator::FromTokens({"al:pha"});
  ASSERT_TRUE(colon.ok()) << colon.status();
  EXPECT_TRUE((*colon)->IsAuthorizedHttpHeader("Basic " + absl::Base64Escape("me:al:pha")));
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader("Basic " + absl::Base64Escape("alpha:beta")));
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader("Basic " + absl::Base64Escape("alpha")));  // no colon
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader("Basic " + absl::Base64Escape("me:alph")));
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader("Basic !!not-base64!!"));
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader("Basic "));
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader("alpha"));
  EXPECT_FALSE((*auth)->IsAuthorizedHttpHeader(""));
}

TEST(TokenAuthenticatorTest, ChecksEveryAuthorizationValue) {
  auto auth = TokenAuthenticator::FromTokens({"alpha"});
  ASSERT_TRUE(auth.ok());
  const std::string key = "authorization";
  const std::string wrong = "Bearer nope";
  const std::string right = "Bearer alpha";
  std::multimap<grpc::string_ref, grpc::string_ref> metadata;
  EXPECT_FALSE((*auth)->IsAuthorized(metadata));
  metadata.emplace(key, wrong);
  EXPECT_FALSE((*auth)->IsAuthorized(metadata));
  metadata.emplace(key, right);
  EXPECT_TRUE((*auth)->IsAuthorized(metadata));
}

TEST(TokenAuthenticatorTest, FileSkipsCommentsAndBlankLines) {
  const std::string path = ::testing::TempDir() + "/exs2d_token_auth_test.txt";
  ASSERT_TRUE(exs2d::testing::WriteTextFile(path, "# comment\n\n  tok-1 \ntok-2\n").ok());
  auto auth = TokenAuthenticator::FromFile(path);
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_TRUE((*auth)->IsAuthorizedHeader("Bearer tok-1"));
  EXPECT_TRUE((*auth)->IsAuthorizedHeader("Bearer tok-2"));
  EXPECT_FALSE((*auth)->IsAuthorizedHeader("Bearer # comment"));
}

TEST(TokenAuthenticatorTest, EmptyOrMissingFileIsInvalidArgument) {
  const std::string path = ::testing::TempDir() + "/exs2d_token_auth_empty.txt";
  ASSERT_TRUE(exs2d::testing::WriteTextFile(path, "# nothing\n\n").ok());
  auto empty = TokenAuthenticator::FromFile(path);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(empty.status().message()), HasSubstr("holds no token"));
  EXPECT_EQ(TokenAuthenticator::FromFile("/nonexistent/tokens").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(TokenAuthenticator::FromTokens({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(TokenAuthenticator::FromTokens({""}).status().code(), absl::StatusCode::kInvalidArgument);
}

// Issue 17 point 6: the shipped example secrets are public; a server given one refuses to start.
TEST(TokenAuthenticatorTest, PlaceholderTokensAreRefusedNamingThem) {
  for (const char* placeholder :
       {"exs2d-placeholder-token-replace-me", "CHANGEME", "please-replace-me-now"}) {
    auto auth = TokenAuthenticator::FromTokens({"a-real-token", placeholder});
    ASSERT_FALSE(auth.ok()) << placeholder;
    EXPECT_EQ(auth.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(auth.status().message().find("token 2 is a placeholder"), std::string::npos) << auth.status();
  }
  const std::string path = ::testing::TempDir() + "/exs2d_placeholder_tokens.txt";
  {
    std::ofstream file(path);
    file << "# PLACEHOLDER bearer tokens. NOT A SECRET: replace before deploying.\n"
            "exs2d-placeholder-token-replace-me\n";
  }
  EXPECT_EQ(TokenAuthenticator::FromFile(path).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d
