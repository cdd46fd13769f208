// The box objects lie in on a cell: its workspace rectangle from the table surface (z 0) up to z_max_m, as
// the one workspace-bounds type (common/geometry/workspace_bounds.h) that grounding and the demonstration
// datasets use.
//
// Thread-safety: a pure function.
#ifndef EXS2D_COMMON_CELL_WORKSPACE_BOUNDS_OF_H_
#define EXS2D_COMMON_CELL_WORKSPACE_BOUNDS_OF_H_

#include "common/cell/cell_config.h"
#include "common/geometry/workspace_bounds.h"

namespace exs2d::cell {

inline geometry::WorkspaceBounds BoundsOf(const WorkspaceConfig& workspace) {
  return {workspace.x_min_m, workspace.x_max_m, workspace.y_min_m, workspace.y_max_m, 0.0, workspace.z_max_m};
}

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_WORKSPACE_BOUNDS_OF_H_
