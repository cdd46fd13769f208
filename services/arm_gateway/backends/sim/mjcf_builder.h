// Generates the MJCF (MuJoCo XML) text of one simulated cell: table, static obstacles, the arms as nested
// bodies with hinge joints from their URDF chains, suction cups or parallel grippers (two finger bodies on
// slide joints with force-limited position actuators, no weld), position + velocity actuators, the episode's
// objects (free bodies of box geoms, static bodies for fixtures, or a composite cloth) and one disabled weld
// per suction arm x movable object (x node, for a cloth) that suction activates at run time.
//
// Frames and units: world frame (docs/architecture.md §4), SI. Element names are fixed by the functions below
// so that SimWorld can look them up with mj_name2id; object ids and arm names never appear in the XML (they
// are arbitrary user strings), only their indices. Thread-safety: pure functions. Errors: INVALID_ARGUMENT
// naming the offending field (objects[i].boxes[j].size_m, arms[i].park_joints_rad...).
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
  static std::string ObjectBody(int object);  // a cloth's is its centre node, ClothNodeBody(object, c, c)
  static std::string SuctionWeld(int arm, int object);
  // Cloth objects (SimObjectSpec::cloth): node (i, j) and the weld of arm `arm`'s cup to node i * count + j.
  static std::string ClothNodeBody(int object, int i, int j);
  static std::string ClothNodeWeld(int arm, int object, int node);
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

// The `<body>` element of one cloth object (object.cloth.count > 0) at index `index` of the episode: the
// centre node with its free joint and the composite (node spheres in group 3, a skin in material
// "m<object>"). Its geoms carry the movable objects' collision bits (contype 1, conaffinity 1 | 2 | 4): a
// world around it collides with them through contype 2 / conaffinity 1 (what the cell's table uses). Used by
// BuildMjcf and by the cloth probe test. INVALID_ARGUMENT naming the field for a bad cloth.
absl::StatusOr<std::string> ClothBodyMjcf(const SimObjectSpec& object, int index);

// Returns the MJCF document. Validates its inputs first.
absl::StatusOr<std::string> BuildMjcf(const SimWorldConfig& config, const std::vector<UrdfChain>& chains,
                                      const std::vector<SimObjectSpec>& objects);

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MJCF_BUILDER_H_
