// The cell's tool-tip safety envelope (CellConfig::safety_envelope): one definition shared by the
// coordinator, which plans only states whose tool tips lie inside it, and the arm gateway's safety layer,
// which refuses any trajectory waypoint whose tool tip leaves it.
//
// The envelope is the axis-aligned world box
//   x in [workspace.x_min_m - margin_xy_m, workspace.x_max_m + margin_xy_m],
//   y in [workspace.y_min_m - margin_xy_m, workspace.y_max_m + margin_xy_m],
//   z in [z_min_m, z_max_m],
// boundaries included. Frames and units: world frame, meters.
//
// Thread-safety: pure functions. No status codes: the config is validated when it is loaded.
#ifndef EXS2D_COMMON_CELL_SAFETY_ENVELOPE_H_
#define EXS2D_COMMON_CELL_SAFETY_ENVELOPE_H_

#include <string>

#include "Eigen/Core"
#include "common/cell/cell_config.h"

namespace exs2d::cell {

// The envelope as a world-frame box (min and max corners).
struct EnvelopeBox {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

EnvelopeBox SafetyEnvelopeBox(const CellConfig& cell);

// True when the tool tip (world frame) lies inside the envelope (boundary included). False for non-finite
// input.
bool ToolTipInsideEnvelope(const CellConfig& cell, const Eigen::Vector3d& tool_tip_world_m);

// The same test against a precomputed box, for hot loops (the coordinator's validity checker).
bool InsideEnvelopeBox(const EnvelopeBox& box, const Eigen::Vector3d& tool_tip_world_m);

// Human-readable reason why the tip is outside, naming each violated bound, e.g.
// "x 0.812 m > 0.740 m (workspace x max 0.490 + margin 0.250)"; empty when the tip is inside.
std::string DescribeEnvelopeViolation(const CellConfig& cell, const Eigen::Vector3d& tool_tip_world_m);

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_SAFETY_ENVELOPE_H_
