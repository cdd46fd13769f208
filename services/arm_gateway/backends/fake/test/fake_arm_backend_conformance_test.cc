#include "services/arm_gateway/backends/fake/fake_arm_backend.h"
#include "services/arm_gateway/test/arm_backend_conformance.h"

namespace exs2d::arm_gateway::testing {
namespace {

ArmBackendConformanceParams FakeParams() {
  ArmBackendConformanceParams params;
  params.name = "fake";
  params.expected_backend_name = "fake";
  params.expected_arms = {{"left", 6}, {"right", 6}};
  params.make_backend = []() -> absl::StatusOr<std::unique_ptr<ArmBackend>> {
    auto backend = fake::FakeArmBackend::Create(fake::FakeArmBackend::TwoArmTestCellOptions());
    if (!backend.ok()) return backend.status();
    return std::unique_ptr<ArmBackend>(std::move(*backend));
  };
  params.takes_time = true;  // Simulated time: elapsed follows the waypoint times.
  params.supports_capture = true;
  return params;
}

INSTANTIATE_TEST_SUITE_P(Fake, ArmBackendConformanceTest, ::testing::Values(FakeParams()),
                         ConformanceParamName);

}  // namespace
}  // namespace exs2d::arm_gateway::testing
