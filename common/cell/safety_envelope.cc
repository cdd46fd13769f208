#include "common/cell/safety_envelope.h"

#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace exs2d::cell {

EnvelopeBox SafetyEnvelopeBox(const CellConfig& cell) {
  const WorkspaceConfig& w = cell.workspace;
  const SafetyEnvelope& e = cell.safety_envelope;
  EnvelopeBox box;
  box.min_m = Eigen::Vector3d(w.x_min_m - e.margin_xy_m, w.y_min_m - e.margin_xy_m, e.z_min_m);
  box.max_m = Eigen::Vector3d(w.x_max_m + e.margin_xy_m, w.y_max_m + e.margin_xy_m, e.z_max_m);
  return box;
}

bool InsideEnvelopeBox(const EnvelopeBox& box, const Eigen::Vector3d& tool_tip_world_m) {
  // Written as negated comparisons so that NaN is outside.
  for (int i = 0; i < 3; ++i) {
    if (!(tool_tip_world_m[i] >= box.min_m[i] && tool_tip_world_m[i] <= box.max_m[i])) return false;
  }
  return true;
}

bool ToolTipInsideEnvelope(const CellConfig& cell, const Eigen::Vector3d& tool_tip_world_m) {
  return InsideEnvelopeBox(SafetyEnvelopeBox(cell), tool_tip_world_m);
}

std::string DescribeEnvelopeViolation(const CellConfig& cell, const Eigen::Vector3d& tool_tip_world_m) {
  const EnvelopeBox box = SafetyEnvelopeBox(cell);
  const WorkspaceConfig& w = cell.workspace;
  const double margin = cell.safety_envelope.margin_xy_m;
  const double workspace_min[2] = {w.x_min_m, w.y_min_m};
  const double workspace_max[2] = {w.x_max_m, w.y_max_m};
  const char* axis[3] = {"x", "y", "z"};
  std::vector<std::string> reasons;
  for (int i = 0; i < 3; ++i) {
    const double v = tool_tip_world_m[i];
    if (!(v == v)) {
      reasons.push_back(absl::StrFormat("%s is not a number", axis[i]));
    } else if (v < box.min_m[i]) {
      reasons.push_back(
          i < 2 ? absl::StrFormat("%s %.3f m < %.3f m (workspace %s min %.3f - margin %.3f)", axis[i], v,
                                  box.min_m[i], axis[i], workspace_min[i], margin)
                : absl::StrFormat("z %.3f m < %.3f m (safety_envelope.z_min_m)", v, box.min_m[i]));
    } else if (v > box.max_m[i]) {
      reasons.push_back(
          i < 2 ? absl::StrFormat("%s %.3f m > %.3f m (workspace %s max %.3f + margin %.3f)", axis[i], v,
                                  box.max_m[i], axis[i], workspace_max[i], margin)
                : absl::StrFormat("z %.3f m > %.3f m (safety_envelope.z_max_m)", v, box.max_m[i]));
    }
  }
  return absl::StrJoin(reasons, ", ");
}

}  // namespace exs2d::cell
