// The ExS2D contract suite, usable against ANY server that claims to implement one of our services — ours,
// or one someone else wrote (an arm gateway for another robot, in Python): health, reflection (the server's
// services and methods match the compiled descriptors exactly), and behavioural checks per service (well-formed
// answers and the right error codes for the requests it sends).
//
//   exs2d_contract_check --target=127.0.0.1:50054 --service=exs2d.arm.v1.ArmGatewayService
//
// Checks only send requests that cannot move a robot (bad requests, reads, simulation-only calls on a world
// they create themselves), so pointing the tool at a hardware cell is safe.
//
// Thread-safety: RunContractChecks is reentrant.
#ifndef EXS2D_TESTS_CONTRACT_CONTRACT_CHECKS_H_
#define EXS2D_TESTS_CONTRACT_CONTRACT_CHECKS_H_

#include <memory>
#include <string>
#include <vector>

#include <grpcpp/channel.h>

namespace exs2d::contract {

struct CheckResult {
  std::string name;     // "health", "reflection", "arm.list_arms", ...
  bool passed = false;
  std::string detail;   // Why it failed, or what it saw.
};

struct ContractOptions {
  std::string service;        // Full proto name, e.g. "exs2d.grounding.v1.GroundingService".
  std::string bearer_token;   // Sent on every call except health and reflection when non-empty.
  int deadline_ms = 10000;
};

// Every ExS2D service name the suite knows.
std::vector<std::string> KnownServices();

// Runs health, reflection and the service's behavioural checks.
std::vector<CheckResult> RunContractChecks(const std::shared_ptr<grpc::Channel>& channel,
                                           const ContractOptions& options);

}  // namespace exs2d::contract

#endif  // EXS2D_TESTS_CONTRACT_CONTRACT_CHECKS_H_
