// The box a cell's objects lie in and its heightmap covers: axis-aligned in the world frame, meters (Ravens'
// `bounds`; heights are measured from z_min_m). The one type for the grounding's requests and observations,
// the demonstration datasets and the tools that record them. It comes from the cell file's `workspace:`
// (cell::BoundsOf(WorkspaceConfig): the table surface at z 0 up to z_max_m).
//
// Thread-safety: a plain value.
#ifndef EXS2D_COMMON_GEOMETRY_WORKSPACE_BOUNDS_H_
#define EXS2D_COMMON_GEOMETRY_WORKSPACE_BOUNDS_H_

namespace exs2d::geometry {

struct WorkspaceBounds {
  double x_min_m = 0.0;
  double x_max_m = 0.0;
  double y_min_m = 0.0;
  double y_max_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;

  friend bool operator==(const WorkspaceBounds& a, const WorkspaceBounds& b) {
    return a.x_min_m == b.x_min_m && a.x_max_m == b.x_max_m && a.y_min_m == b.y_min_m &&
           a.y_max_m == b.y_max_m && a.z_min_m == b.z_min_m && a.z_max_m == b.z_max_m;
  }
  friend bool operator!=(const WorkspaceBounds& a, const WorkspaceBounds& b) { return !(a == b); }
};

}  // namespace exs2d::geometry

#endif  // EXS2D_COMMON_GEOMETRY_WORKSPACE_BOUNDS_H_
