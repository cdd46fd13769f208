// exs2d_contract_check: checks a running server against an ExS2D service contract.
//
//   exs2d_contract_check --target=127.0.0.1:50054 --service=exs2d.arm.v1.ArmGatewayService
//   EXS2D_CONTRACT_TARGET=host:port exs2d_contract_check --service=...   (the environment names the target)
//   exs2d_contract_check --target=... --service=... --tls_ca=ca.pem --token=secret --json
//
// Exit code 0 when every check passed, 1 when one failed, 2 for bad flags.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include <grpcpp/grpcpp.h>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_join.h"
#include "nlohmann/json.hpp"
#include "tests/contract/contract_checks.h"

ABSL_FLAG(std::string, target, "", "Server address (host:port); default $EXS2D_CONTRACT_TARGET.");
ABSL_FLAG(std::string, service, "", "Full service name, e.g. exs2d.grounding.v1.GroundingService.");
ABSL_FLAG(std::string, token, "", "Bearer token for the service's RPCs; default $EXS2D_CONTRACT_TOKEN.");
ABSL_FLAG(std::string, tls_ca, "", "PEM CA file: connect with TLS verifying the server against it.");
ABSL_FLAG(bool, json, false, "Print results as JSON.");
ABSL_FLAG(int, deadline_ms, 10000, "Deadline of each call.");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("Checks a server against an ExS2D service contract.");
  absl::ParseCommandLine(argc, argv);
  std::string target = absl::GetFlag(FLAGS_target);
  if (target.empty() && std::getenv("EXS2D_CONTRACT_TARGET") != nullptr) target = std::getenv("EXS2D_CONTRACT_TARGET");
  std::string token = absl::GetFlag(FLAGS_token);
  if (token.empty() && std::getenv("EXS2D_CONTRACT_TOKEN") != nullptr) token = std::getenv("EXS2D_CONTRACT_TOKEN");
  const std::string service = absl::GetFlag(FLAGS_service);
  if (target.empty() || service.empty()) {
    std::fprintf(stderr, "need --target (or EXS2D_CONTRACT_TARGET) and --service (one of: %s)\n",
                 absl::StrJoin(exs2d::contract::KnownServices(), ", ").c_str());
    return 2;
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!absl::GetFlag(FLAGS_tls_ca).empty()) {
    std::ifstream in(absl::GetFlag(FLAGS_tls_ca));
    if (!in) {
      std::fprintf(stderr, "cannot read --tls_ca %s\n", absl::GetFlag(FLAGS_tls_ca).c_str());
      return 2;
    }
    std::stringstream pem;
    pem << in.rdbuf();
    grpc::SslCredentialsOptions options;
    options.pem_root_certs = pem.str();
    credentials = grpc::SslCredentials(options);
  }
  auto channel = grpc::CreateChannel(target, credentials);
  exs2d::contract::ContractOptions options;
  options.service = service;
  options.bearer_token = token;
  options.deadline_ms = absl::GetFlag(FLAGS_deadline_ms);
  const auto results = exs2d::contract::RunContractChecks(channel, options);
  int failed = 0;
  nlohmann::json json = nlohmann::json::array();
  for (const auto& result : results) {
    if (!result.passed) ++failed;
    json.push_back({{"check", result.name}, {"passed", result.passed}, {"detail", result.detail}});
    if (!absl::GetFlag(FLAGS_json)) {
      std::printf("%s %-55s %s\n", result.passed ? "PASS" : "FAIL", result.name.c_str(), result.detail.c_str());
    }
  }
  if (absl::GetFlag(FLAGS_json)) {
    std::cout << json.dump(2) << std::endl;
  } else {
    std::printf("%zu passed, %d failed\n", results.size() - failed, failed);
  }
  return failed == 0 ? 0 : 1;
}
