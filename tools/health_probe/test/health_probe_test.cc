// Runs the exs2d_health_probe binary against an in-process ServerRunner on 127.0.0.1:0 and checks its exit
// code for every documented case (health_probe_main.cc): SERVING 0, answered-but-not-serving 1, no answer 2,
// bad usage 3; plaintext and TLS.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/config/server_config.h"
#include "common/server/server_runner.h"
#include "common/server/test/test_certificates.h"
#include "common/server/test/test_service.h"
#include "server_test.grpc.pb.h"

extern char** environ;

namespace exs2d {
namespace {

using ::exs2d::common::test::v1::TestService;
using ::exs2d::testing::TestServiceImpl;

constexpr char kTestServiceName[] = "exs2d.common.test.v1.TestService";

std::string ProbePath() {
  const char* binary_dir = std::getenv("EXS2D_BINARY_DIR");
  return absl::StrCat(binary_dir != nullptr ? binary_dir : "build", "/bin/exs2d_health_probe");
}

// Runs the probe with `arguments` and returns its exit code (-1 if it did not exit normally).
int RunProbe(const std::vector<std::string>& arguments) {
  std::vector<std::string> storage = {ProbePath()};
  storage.insert(storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& argument : storage) argv.push_back(argument.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

ServerConfig LocalConfig() {
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.shutdown_grace_s = 1;
  return config;
}

class HealthProbeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service_)});
    ASSERT_TRUE(runner.ok()) << runner.status();
    runner_ = std::move(*runner);
    address_ = absl::StrCat("--addr=", runner_->address());
  }

  TestServiceImpl service_;
  std::unique_ptr<ServerRunner> runner_;
  std::string address_;
};

TEST_F(HealthProbeTest, ServingServerExitsZero) {
  runner_->SetServing(true);
  EXPECT_EQ(RunProbe({address_}), 0);
  EXPECT_EQ(RunProbe({address_, absl::StrCat("--service=", kTestServiceName)}), 0);
}

TEST_F(HealthProbeTest, NotServingServerExitsOne) {
  EXPECT_EQ(RunProbe({address_, "--timeout_s=5"}), 1);
}

TEST_F(HealthProbeTest, OneServiceNotServingIsSeenByName) {
  runner_->SetServing(true);
  ASSERT_TRUE(runner_->SetServing(kTestServiceName, false).ok());
  EXPECT_EQ(RunProbe({address_, "--service", kTestServiceName}), 1);
}

TEST_F(HealthProbeTest, UnknownServiceNameExitsOne) {
  runner_->SetServing(true);
  EXPECT_EQ(RunProbe({address_, "--service=exs2d.nope.v1.NopeService"}), 1);
}

TEST_F(HealthProbeTest, NothingListeningExitsTwo) {
  const std::string address = address_;
  runner_->Shutdown(absl::ZeroDuration());
  runner_.reset();
  EXPECT_EQ(RunProbe({address, "--timeout_s=2"}), 2);
}

TEST_F(HealthProbeTest, ShuttingDownServerIsNoLongerServing) {
  runner_->SetServing(true);
  ASSERT_EQ(RunProbe({address_}), 0);
  runner_->health().Shutdown();
  EXPECT_EQ(RunProbe({address_}), 1);
}

TEST(HealthProbeUsageTest, BadCommandLinesExitThree) {
  EXPECT_EQ(RunProbe({}), 3);
  EXPECT_EQ(RunProbe({"--addr=127.0.0.1:1", "--timeout_s=abc"}), 3);
  EXPECT_EQ(RunProbe({"--addr=127.0.0.1:1", "--timeout_s=-1"}), 3);
  EXPECT_EQ(RunProbe({"--addr=127.0.0.1:1", "--colour=blue"}), 3);
  EXPECT_EQ(RunProbe({"--addr=127.0.0.1:1", "--tls_cert=a.pem"}), 3);
  EXPECT_EQ(RunProbe({"--addr=127.0.0.1:1", "--tls_ca=/nonexistent/ca.pem"}), 3);
  EXPECT_EQ(RunProbe({"--help"}), 0);
}

class HealthProbeTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto certs = exs2d::testing::MakeTestCertificates(::testing::TempDir() + "/exs2d_health_probe_tls");
    ASSERT_TRUE(certs.ok()) << certs.status();
    certs_ = *certs;
  }

  std::unique_ptr<ServerRunner> StartTls(bool mutual) {
    ServerConfig config = LocalConfig();
    config.tls.cert_file = certs_.server_cert;
    config.tls.key_file = certs_.server_key;
    if (mutual) {
      config.tls.client_ca_file = certs_.ca_cert;
      config.tls.require_client_cert = true;
    }
    auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_)});
    EXPECT_TRUE(runner.ok()) << runner.status();
    if (!runner.ok()) return nullptr;
    (*runner)->SetServing(true);
    return std::move(*runner);
  }

  exs2d::testing::TestCertificates certs_;
  TestServiceImpl service_;
};

TEST_F(HealthProbeTlsTest, TlsServerAnswersOnlyAProbeThatTrustsItsCa) {
  std::unique_ptr<ServerRunner> runner = StartTls(/*mutual=*/false);
  ASSERT_NE(runner, nullptr);
  const std::string address = absl::StrCat("--addr=", runner->address());
  EXPECT_EQ(RunProbe({address, absl::StrCat("--tls_ca=", certs_.ca_cert)}), 0);
  EXPECT_EQ(RunProbe({address, absl::StrCat("--tls_ca=", certs_.other_ca_cert)}), 2);
  EXPECT_EQ(RunProbe({address}), 2);
}

TEST_F(HealthProbeTlsTest, MutualTlsNeedsTheClientCertificate) {
  std::unique_ptr<ServerRunner> runner = StartTls(/*mutual=*/true);
  ASSERT_NE(runner, nullptr);
  const std::string address = absl::StrCat("--addr=", runner->address());
  EXPECT_EQ(RunProbe({address, absl::StrCat("--tls_ca=", certs_.ca_cert)}), 2);
  EXPECT_EQ(RunProbe({address, absl::StrCat("--tls_ca=", certs_.ca_cert),
                      absl::StrCat("--tls_cert=", certs_.client_cert),
                      absl::StrCat("--tls_key=", certs_.client_key)}),
            0);
}

}  // namespace
}  // namespace exs2d
