// Generates the MJCF (MuJoCo XML) text of one simulated cell: table, static obstacles, the arms as nested
// bodies with hinge joints from their URDF chains, suction cups or parallel grippers (two finger bodies on
// slide joints with force-limited position actuators, no weld), position + velocity actuators, the episode's
// objects (free bodies of box geoms, or static bodies for fixtures) and one disabled weld per suction arm x
// movable object that suction activates at run time.
//
// Frames and units: world frame (docs/architecture.md §4), SI. Element names are fixed by the functions below
// so that SimWorld can look them up with mj_name2id; object ids and arm names never appear in the XML (they
// are arbitrary user strings), only their indices. Thread-safety: pure functions. Errors: INVALID_ARGUMENT
// naming the offending field (objects[i].boxes[j].size_m, arms[i].home_joints_rad...).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MJCF_BUILDER_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MJCF_BUILDER_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/arm_gateway/backends/sim/sim_types.h"
#include "services/arm_gateway/backends/sim/urdf_chain.h"

namespace exs2d::arm_gateway::sim {

// Names of the generated MJCF elements. arm = index into config.arms, joint = index among the arm's
// revolute joints, object = index into the objects vector.
struct MjcfNames {
  static std::string Joint(int arm, int joint);
  static std::string PositionActuator(int arm, int joint);
  static std::string VelocityActuator(int arm, int joint);
  static std::string ToolBody(int arm);   // body of the tool frame (cup tip at its origin)
  static std::string TipSite(int arm);
  static std::string CupGeom(int arm);
  static std::string ObjectBody(int object);
  static std::string SuctionWeld(int arm, int object);
  // Parallel gripper: finger 0 closes from -x, finger 1 from +x (tool frame).
  static std::string FingerJoint(int arm, int finger);
  static std::string FingerActuator(int arm, int finger);
  static std::string FingerGeom(int arm, int finger);
};

// Checks the cell configuration (arms, table, obstacles, camera, physics) against the parsed chains
// (chains[i] belongs to config.arms[i]).
absl::Status ValidateWorldConfig(const SimWorldConfig& config, const std::vector<UrdfChain>& chains);

// Checks one episode's objects.
absl::Status ValidateObjects(const std::vector<SimObjectSpec>& objects);

// Returns the MJCF document. Validates its inputs first.
absl::StatusOr<std::string> BuildMjcf(const SimWorldConfig& config, const std::vector<UrdfChain>& chains,
                                      const std::vector<SimObjectSpec>& objects);

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MJCF_BUILDER_H_
