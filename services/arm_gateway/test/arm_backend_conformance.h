// The conformance test suite every ArmBackend must pass (CONVENTIONS: one shared suite per interface, as
// Drake's collision_checker_abstract_test_suite.h). A backend's test binary instantiates it with a factory:
//
//   #include "services/arm_gateway/test/arm_backend_conformance.h"
//   namespace exs2d::arm_gateway::testing {
//   ArmBackendConformanceParams FakeParams() {
//     ArmBackendConformanceParams params;
//     params.name = "fake";
//     params.expected_backend_name = "fake";
//     params.expected_arms = {{"left", 6}, {"right", 6}};
//     params.make_backend = [] { ... return std::unique_ptr<ArmBackend>(...); };
//     return params;
//   }
//   INSTANTIATE_TEST_SUITE_P(Fake, ArmBackendConformanceTest, ::testing::Values(FakeParams()),
//                            ConformanceParamName);
//   }  // namespace exs2d::arm_gateway::testing
//
// and links the CMake target exs2d_arm_gateway_backend_conformance (an OBJECT library, so the TEST_P bodies
// are not dropped by the linker).
//
// What the suite checks: the arms are listed with their names and joint counts; a round reaches its target;
// suction events show in the gripper state; EmergencyStop latches and refuses motion (FAILED_PRECONDITION)
// until ResetFault; cancel and EmergencyStop during a round stop it (kStopped, target not reached); unknown
// arms and malformed points are INVALID_ARGUMENT; arms not commanded stay idle; the progress callback is
// called during motion with non-decreasing (for backends that take time: increasing) elapsed time; Capture
// returns a frame of the camera's size or UNIMPLEMENTED.
//
// Contract the suite assumes of a backend: a fresh backend from make_backend() has healthy, idle, released
// arms whose target (make_target) is reachable by a straight joint-space move; progress is reported at least
// after every waypoint reached (the suite cancels from inside the progress callback).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_TEST_ARM_BACKEND_CONFORMANCE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_TEST_ARM_BACKEND_CONFORMANCE_H_

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway::testing {

struct ArmBackendConformanceParams {
  std::string name;  // Instantiation name (letters, digits, underscores).
  std::function<absl::StatusOr<std::unique_ptr<ArmBackend>>()> make_backend;
  std::string expected_backend_name;
  std::vector<std::pair<std::string, int>> expected_arms;  // (name, dof) in cell order.
  // Joint target of a round from the arm's current state; empty = every joint + 0.1 rad.
  std::function<Eigen::VectorXd(const ArmStatus&)> make_target;
  // Time of the last waypoint of a round (s), on the round clock.
  double round_duration_s = 0.5;
  // "Reached" tolerance on every joint (rad).
  double position_tolerance_rad = 0.02;
  // The backend really takes time: progress elapsed must increase during a round.
  bool takes_time = true;
  bool supports_capture = true;
};

class ArmBackendConformanceTest : public ::testing::TestWithParam<ArmBackendConformanceParams> {
 protected:
  void SetUp() override;

  std::vector<ArmStatus> States();
  Eigen::VectorXd TargetFor(const ArmStatus& state) const;
  // A three-waypoint straight move (current, midpoint, target) for the named arm.
  ArmMotion MoveToTarget(const ArmStatus& state) const;

  std::unique_ptr<ArmBackend> backend_;
};

// gtest prints the instantiation name instead of the parameter's bytes.
void PrintTo(const ArmBackendConformanceParams& params, std::ostream* os);

std::string ConformanceParamName(const ::testing::TestParamInfo<ArmBackendConformanceParams>& info);

}  // namespace exs2d::arm_gateway::testing

#endif  // EXS2D_SERVICES_ARM_GATEWAY_TEST_ARM_BACKEND_CONFORMANCE_H_
