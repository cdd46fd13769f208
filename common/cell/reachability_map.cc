#include "common/cell/reachability_map.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "common/status/status_macros.h"

namespace exs2d::cell {

absl::StatusOr<ReachabilityMap> ComputeReachability(const CellModel& cell, const ReachabilityOptions& options) {
  if (!(options.cell_size_m > 0.0)) return absl::InvalidArgumentError("cell_size_m: must be > 0");
  if (options.tip_heights_m.empty()) return absl::InvalidArgumentError("tip_heights_m: must not be empty");
  if (options.yaws_rad.empty()) return absl::InvalidArgumentError("yaws_rad: must not be empty");
  if (options.ik_random_restarts < 0) return absl::InvalidArgumentError("ik_random_restarts: must be >= 0");
  const WorkspaceConfig& workspace = cell.config().workspace;
  ReachabilityMap map;
  map.cell_size_m = options.cell_size_m;
  map.rows = std::max(1, static_cast<int>(std::floor((workspace.x_max_m - workspace.x_min_m) / options.cell_size_m)));
  map.cols = std::max(1, static_cast<int>(std::floor((workspace.y_max_m - workspace.y_min_m) / options.cell_size_m)));
  // Centre the grid in the rectangle.
  map.x0_m = (workspace.x_min_m + workspace.x_max_m) / 2.0 - (map.rows - 1) * options.cell_size_m / 2.0;
  map.y0_m = (workspace.y_min_m + workspace.y_max_m) / 2.0 - (map.cols - 1) * options.cell_size_m / 2.0;

  robot::IkOptions ik_options = cell.arms().front().ik->options();
  ik_options.return_first_solution = true;
  ik_options.random_restarts = options.ik_random_restarts;

  for (const CellArm& arm : cell.arms()) {
    map.arm_names.push_back(arm.name);
    ASSIGN_OR_RETURN(std::unique_ptr<robot::InverseKinematics> ik,
                     robot::InverseKinematics::Create(arm.robot, ik_options));
    // One arm alone among the static obstacles.
    std::vector<robot::ArmPlacement> placement = {{arm.name, arm.collision, arm.base_in_world, std::nullopt}};
    ASSIGN_OR_RETURN(std::unique_ptr<robot::CellCollisionChecker> checker,
                     robot::CellCollisionChecker::Create(std::move(placement), cell.StaticObstacles()));
    robot::IkAcceptFn accept = nullptr;
    if (options.check_collisions) {
      accept = [&checker](const Eigen::VectorXd& q) { return checker->IsCollisionFree(q.data()); };
    }
    const Eigen::Isometry3d world_to_base = arm.base_in_world.inverse();
    std::vector<uint8_t> reachable(static_cast<size_t>(map.rows) * map.cols, 0);
    std::vector<uint8_t> all_yaws(reachable.size(), 0);
    // Seeds carried from cell to cell: neighbouring targets have neighbouring solutions.
    std::vector<Eigen::VectorXd> last(options.tip_heights_m.size() * options.yaws_rad.size(),
                                      arm.park_joints);
    for (int row = 0; row < map.rows; ++row) {
      for (int col = 0; col < map.cols; ++col) {
        bool every_height_some_yaw = true;
        bool every_height_every_yaw = true;
        for (size_t h = 0; h < options.tip_heights_m.size() && every_height_some_yaw; ++h) {
          bool some_yaw = false;
          for (size_t y = 0; y < options.yaws_rad.size(); ++y) {
            const Eigen::Isometry3d target = robot::TopDownToolPose(
                Eigen::Vector3d(map.x_m(row), map.y_m(col), options.tip_heights_m[h]), options.yaws_rad[y]);
            Eigen::VectorXd& seed = last[h * options.yaws_rad.size() + y];
            absl::StatusOr<Eigen::VectorXd> q =
                ik->Solve(world_to_base * target, seed, {arm.park_joints}, accept);
            if (q.ok()) {
              some_yaw = true;
              seed = *q;
            } else {
              every_height_every_yaw = false;
            }
          }
          every_height_some_yaw = some_yaw;
        }
        const size_t index = static_cast<size_t>(row) * map.cols + col;
        reachable[index] = every_height_some_yaw;
        all_yaws[index] = every_height_some_yaw && every_height_every_yaw;
      }
    }
    map.reachable.push_back(std::move(reachable));
    map.reachable_all_yaws.push_back(std::move(all_yaws));
  }
  return map;
}

ReachabilitySummary SummarizeReachability(const ReachabilityMap& map) {
  ReachabilitySummary summary;
  summary.cells = map.rows * map.cols;
  const size_t arms = map.arm_names.size();
  summary.arm_fraction.assign(arms, 0.0);
  summary.arm_all_yaws_fraction.assign(arms, 0.0);
  if (summary.cells == 0 || arms == 0) return summary;
  int any = 0;
  int all = 0;
  for (int index = 0; index < summary.cells; ++index) {
    int count = 0;
    for (size_t a = 0; a < arms; ++a) {
      count += map.reachable[a][index];
      summary.arm_fraction[a] += map.reachable[a][index];
      summary.arm_all_yaws_fraction[a] += map.reachable_all_yaws[a][index];
    }
    any += count > 0;
    all += count == static_cast<int>(arms);
  }
  for (size_t a = 0; a < arms; ++a) {
    summary.arm_fraction[a] /= summary.cells;
    summary.arm_all_yaws_fraction[a] /= summary.cells;
  }
  summary.any_fraction = static_cast<double>(any) / summary.cells;
  summary.all_fraction = static_cast<double>(all) / summary.cells;

  // Columns ordered by |y|: the shared band grows while whole columns are reached by every arm.
  std::vector<int> columns(map.cols);
  for (int c = 0; c < map.cols; ++c) columns[c] = c;
  std::sort(columns.begin(), columns.end(),
            [&map](int a, int b) { return std::abs(map.y_m(a)) < std::abs(map.y_m(b)); });
  for (int col : columns) {
    bool shared = true;
    for (int row = 0; row < map.rows && shared; ++row) {
      for (size_t a = 0; a < arms; ++a) shared = shared && map.reachable[a][static_cast<size_t>(row) * map.cols + col];
    }
    if (!shared) break;
    summary.shared_band_half_width_m = std::abs(map.y_m(col)) + map.cell_size_m / 2.0;
  }
  return summary;
}

}  // namespace exs2d::cell
