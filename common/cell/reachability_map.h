// Top-down reachability of a cell's workspace per arm: for each grid cell of the workspace rectangle, can the
// arm put its tool tip there pointing straight down (tool z = world -z), at every tested height, for at
// least one / for every tested yaw, without self-collision or collision with the table and static obstacles?
// (The other arm is ignored: it can move out of the way.)
//
// Grid: rows along world x (row 0 at x_min), columns along world y (column 0 at y_min); cell centres.
// Units: meters, radians.
//
// Thread-safety: pure function of its inputs.
//
// Status codes: INVALID_ARGUMENT for bad options (field named); otherwise what CellModel returns.
#ifndef EXS2D_COMMON_CELL_REACHABILITY_MAP_H_
#define EXS2D_COMMON_CELL_REACHABILITY_MAP_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"

namespace exs2d::cell {

struct ReachabilityOptions {
  double cell_size_m = 0.01;
  std::vector<double> tip_heights_m = {0.02, 0.15, 0.30};  // Tool tip heights above the table.
  std::vector<double> yaws_rad = {0.0, 0.785398163, 1.570796327, 2.356194490};
  bool check_collisions = true;
  int ik_random_restarts = 100;
};

struct ReachabilityMap {
  int rows = 0;  // Along x.
  int cols = 0;  // Along y.
  double x0_m = 0.0;  // Centre of cell (0, 0).
  double y0_m = 0.0;
  double cell_size_m = 0.0;
  std::vector<std::string> arm_names;
  // Per arm, rows * cols flags (index row * cols + col): reachable at every height with at least one yaw.
  std::vector<std::vector<uint8_t>> reachable;
  // Per arm: reachable at every height with every yaw.
  std::vector<std::vector<uint8_t>> reachable_all_yaws;

  double x_m(int row) const { return x0_m + row * cell_size_m; }
  double y_m(int col) const { return y0_m + col * cell_size_m; }
};

struct ReachabilitySummary {
  int cells = 0;
  std::vector<double> arm_fraction;           // Per arm: fraction of cells it reaches.
  std::vector<double> arm_all_yaws_fraction;  // Per arm: fraction reached with every yaw.
  double any_fraction = 0.0;                  // Reached by at least one arm.
  double all_fraction = 0.0;                  // Reached by every arm.
  // Largest w such that every cell with |y| <= w is reached by every arm (-1 when the cells nearest to
  // y = 0 already fail).
  double shared_band_half_width_m = -1.0;
};

absl::StatusOr<ReachabilityMap> ComputeReachability(const CellModel& cell, const ReachabilityOptions& options);
ReachabilitySummary SummarizeReachability(const ReachabilityMap& map);

}  // namespace exs2d::cell

#endif  // EXS2D_COMMON_CELL_REACHABILITY_MAP_H_
