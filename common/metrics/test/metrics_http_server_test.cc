#include "common/metrics/metrics_http_server.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <map>
#include <memory>
#include <string>
#include <utility>

#include "common/server/test/test_certificates.h"
#include "common/server/token_authenticator.h"

namespace exs2d::metrics {
namespace {

MetricsHttpOptions WithTls(MetricsTls tls) {
  MetricsHttpOptions options;
  options.tls = std::move(tls);
  return options;
}

MetricsHttpOptions OnPort(int port) {
  MetricsHttpOptions options;
  options.port = port;
  return options;
}

using ::testing::HasSubstr;
using ::testing::Not;

TEST(MetricsHttpServerTest, ServesTheRegistryAtMetricsOnAKernelChosenPort) {
  MetricRegistry registry;
  MetricFamily<Counter>& hits = registry.AddCounter("hits_total", "Hits.");
  absl::StatusOr<std::unique_ptr<MetricsHttpServer>> server = MetricsHttpServer::Start(&registry, {});
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_GT((*server)->port(), 0);
  EXPECT_EQ((*server)->address(), "127.0.0.1:" + std::to_string((*server)->port()));

  httplib::Client client("127.0.0.1", (*server)->port());
  hits.Get().Increment(7);
  httplib::Result result = client.Get("/metrics");
  ASSERT_TRUE(result) << httplib::to_string(result.error());
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
  EXPECT_THAT(result->body, HasSubstr("\nhits_total 7\n"));

  // Every scrape renders the registry as it is now.
  hits.Get().Increment();
  result = client.Get("/metrics");
  ASSERT_TRUE(result);
  EXPECT_THAT(result->body, HasSubstr("\nhits_total 8\n"));
}

TEST(MetricsHttpServerTest, UnknownPathsAre404AndExtraRoutesSeeTheQuery) {
  MetricRegistry registry;
  std::map<std::string, HttpHandler> routes;
  routes["/hello"] = [](const std::map<std::string, std::string>& query) {
    HttpReply reply;
    reply.content_type = "text/html; charset=utf-8";
    auto name = query.find("name");
    reply.body = "hello " + (name == query.end() ? std::string("nobody") : name->second);
    return reply;
  };
  MetricsHttpOptions options;
  options.routes = std::move(routes);
  auto server = MetricsHttpServer::Start(&registry, std::move(options));
  ASSERT_TRUE(server.ok()) << server.status();
  httplib::Client client("127.0.0.1", (*server)->port());
  httplib::Result missing = client.Get("/nothing-here");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  httplib::Result hello = client.Get("/hello?name=cell");
  ASSERT_TRUE(hello);
  EXPECT_EQ(hello->status, 200);
  EXPECT_EQ(hello->body, "hello cell");
  EXPECT_EQ(hello->get_header_value("Content-Type"), "text/html; charset=utf-8");
}

TEST(MetricsHttpServerTest, WithATokenEveryPathAnswersOnlyARequestBearingIt) {
  MetricRegistry registry;
  registry.AddCounter("hits_total", "Hits.").Get().Increment();
  std::map<std::string, HttpHandler> routes;
  routes["/"] = [](const std::map<std::string, std::string>&) {
    return HttpReply{200, "text/html", "console"};
  };
  absl::StatusOr<std::unique_ptr<TokenAuthenticator>> tokens =
      TokenAuthenticator::FromTokens({"viewer-token-1"});
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  const std::shared_ptr<const TokenAuthenticator> authenticator = *std::move(tokens);
  MetricsHttpOptions options;
  options.routes = std::move(routes);
  options.authorize = [authenticator](const std::string& authorization) {
    return authenticator->IsAuthorizedHttpHeader(authorization);
  };
  auto server = MetricsHttpServer::Start(&registry, std::move(options));
  ASSERT_TRUE(server.ok()) << server.status();
  httplib::Client client("127.0.0.1", (*server)->port());
  for (const char* path : {"/metrics", "/", "/nothing-here"}) {
    SCOPED_TRACE(path);
    httplib::Result anonymous = client.Get(path);
    ASSERT_TRUE(anonymous);
    EXPECT_EQ(anonymous->status, 401);
    EXPECT_THAT(anonymous->get_header_value("WWW-Authenticate"), HasSubstr("Basic realm=\"exs2d\""));
    EXPECT_THAT(anonymous->body, Not(HasSubstr("hits_total")));
    httplib::Result wrong = client.Get(path, {{"Authorization", "Bearer viewer-token-2"}});
    ASSERT_TRUE(wrong);
    EXPECT_EQ(wrong->status, 401);
  }
  // Prometheus' bearer token and a browser's basic credentials (any user, the token as password).
  httplib::Result bearer = client.Get("/metrics", {{"Authorization", "Bearer viewer-token-1"}});
  ASSERT_TRUE(bearer);
  EXPECT_EQ(bearer->status, 200);
  EXPECT_THAT(bearer->body, HasSubstr("\nhits_total 1\n"));
  client.set_basic_auth("operator", "viewer-token-1");
  httplib::Result basic = client.Get("/");
  ASSERT_TRUE(basic);
  EXPECT_EQ(basic->status, 200);
  EXPECT_EQ(basic->body, "console");
  client.set_basic_auth("operator", "viewer-token-");
  httplib::Result prefix = client.Get("/");
  ASSERT_TRUE(prefix);
  EXPECT_EQ(prefix->status, 401);
}

TEST(MetricsHttpServerTest, WithACertificateItIsHttpsAndAPlainRequestGetsNoFigures) {
  absl::StatusOr<testing::TestCertificates> pki =
      testing::MakeTestCertificates(::testing::TempDir() + "/exs2d_metrics_https");
  ASSERT_TRUE(pki.ok()) << pki.status();
  MetricRegistry registry;
  registry.AddCounter("hits_total", "Hits.").Get().Increment(3);
  auto server = MetricsHttpServer::Start(&registry, WithTls({pki->server_cert, pki->server_key}));
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_STREQ((*server)->scheme(), "https");

  // A client that trusts the CA and checks the name gets the figures; one that trusts another CA does not.
  httplib::SSLClient client("127.0.0.1", (*server)->port());
  client.set_ca_cert_path(pki->ca_cert.c_str());
  client.enable_server_certificate_verification(true);
  httplib::Result result = client.Get("/metrics");
  ASSERT_TRUE(result) << httplib::to_string(result.error());
  EXPECT_EQ(result->status, 200);
  EXPECT_THAT(result->body, HasSubstr("\nhits_total 3\n"));
  httplib::SSLClient stranger("127.0.0.1", (*server)->port());
  stranger.set_ca_cert_path(pki->other_ca_cert.c_str());
  stranger.enable_server_certificate_verification(true);
  EXPECT_FALSE(stranger.Get("/metrics"));

  // Plain HTTP on the HTTPS port: no TLS handshake, no figures.
  httplib::Client plain("127.0.0.1", (*server)->port());
  plain.set_read_timeout(2, 0);
  httplib::Result cleartext = plain.Get("/metrics");
  EXPECT_TRUE(!cleartext || cleartext->body.find("hits_total") == std::string::npos);

  // A certificate that does not load stops the start, naming the files.
  auto broken = MetricsHttpServer::Start(&registry, WithTls({pki->server_cert, pki->client_key}));
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(broken.status().message()), HasSubstr(pki->server_cert));
  auto missing = MetricsHttpServer::Start(&registry, WithTls({"/nonexistent/server.crt", pki->server_key}));
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MetricsHttpServerTest, ABusyPortIsUnavailableAndABadPortInvalid) {
  MetricRegistry registry;
  auto first = MetricsHttpServer::Start(&registry, {});
  ASSERT_TRUE(first.ok()) << first.status();
  auto second = MetricsHttpServer::Start(&registry, OnPort((*first)->port()));
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable) << second.status();
  EXPECT_EQ(MetricsHttpServer::Start(&registry, OnPort(70000)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MetricsHttpServer::Start(nullptr, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MetricsHttpServerTest, StopEndsServingAndCanBeRepeated) {
  MetricRegistry registry;
  auto server = MetricsHttpServer::Start(&registry, {});
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->port();
  (*server)->Stop();
  (*server)->Stop();
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(1, 0);
  EXPECT_FALSE(client.Get("/metrics"));
}

}  // namespace
}  // namespace exs2d::metrics
