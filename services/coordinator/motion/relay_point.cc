#include "services/coordinator/motion/relay_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "common/cell/scene_obstacles.h"
#include "common/robot/pose_utils.h"

namespace exs2d::coordinator {
namespace {

// An oriented rectangle in the table plane.
struct Footprint {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector2d half = Eigen::Vector2d::Zero();

  std::array<Eigen::Vector2d, 2> Axes() const {
    return {Eigen::Vector2d(std::cos(yaw_rad), std::sin(yaw_rad)),
            Eigen::Vector2d(-std::sin(yaw_rad), std::cos(yaw_rad))};
  }
  // Half the footprint's extent along unit `axis`.
  double Radius(const Eigen::Vector2d& axis) const {
    const std::array<Eigen::Vector2d, 2> own = Axes();
    return half.x() * std::abs(own[0].dot(axis)) + half.y() * std::abs(own[1].dot(axis));
  }
};

double YawOf(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d x = pose.rotation().col(0);
  return std::atan2(x.y(), x.x());
}

Footprint FootprintOf(const robot::BoxObstacle& box) {
  Footprint footprint;
  footprint.centre = box.pose_in_world.translation().head<2>();
  footprint.yaw_rad = YawOf(box.pose_in_world);
  footprint.half = 0.5 * box.size_m.head<2>();
  return footprint;
}

// Separating-axis test of two rectangles (touching counts as overlapping).
bool Overlap(const Footprint& a, const Footprint& b) {
  const Eigen::Vector2d d = b.centre - a.centre;
  const std::array<Eigen::Vector2d, 2> axes_a = a.Axes();
  const std::array<Eigen::Vector2d, 2> axes_b = b.Axes();
  for (const std::array<Eigen::Vector2d, 2>* axes : {&axes_a, &axes_b}) {
    for (const Eigen::Vector2d& axis : *axes) {
      if (std::abs(d.dot(axis)) > a.Radius(axis) + b.Radius(axis)) return false;
    }
  }
  return true;
}

bool InsideWorkspace(const cell::WorkspaceConfig& workspace, const Footprint& footprint) {
  const double rx = footprint.Radius(Eigen::Vector2d::UnitX());
  const double ry = footprint.Radius(Eigen::Vector2d::UnitY());
  return footprint.centre.x() - rx >= workspace.x_min_m && footprint.centre.x() + rx <= workspace.x_max_m &&
         footprint.centre.y() - ry >= workspace.y_min_m && footprint.centre.y() + ry <= workspace.y_max_m;
}

bool SolvesAt(const cell::CellArm& arm, const Eigen::Vector3d& position, double yaw_rad,
              const Eigen::VectorXd& seed, const robot::IkAcceptFn& accept, Eigen::VectorXd* solution) {
  absl::StatusOr<Eigen::VectorXd> q =
      arm.SolveIkInWorld(robot::TopDownToolPose(position, yaw_rad), seed, {arm.park_joints}, accept);
  if (!q.ok()) return false;
  if (solution != nullptr) *solution = *std::move(q);
  return true;
}

}  // namespace

double TableTopZ(const cell::CellModel& cell) {
  const cell::BoxConfig& table = cell.config().table;
  return table.pose_in_world.translation().z() + 0.5 * table.size_m.z();
}

bool ReachesTopDown(const cell::CellArm& arm, const Eigen::Vector3d& position, double yaw_rad,
                    double approach_height_m, const Eigen::VectorXd& seed, const robot::IkAcceptFn& accept,
                    const CartesianPathOptions& cartesian) {
  static constexpr double kDeltas[] = {0.0, M_PI / 2, -M_PI / 2, M_PI};
  const Eigen::Vector3d hover = position + Eigen::Vector3d(0, 0, approach_height_m);
  auto accepted = [&](const Eigen::VectorXd& q) { return !accept || accept(q); };
  for (double delta : kDeltas) {
    const double yaw = yaw_rad + delta;
    Eigen::VectorXd q_hover;
    if (!SolvesAt(arm, hover, yaw, seed, accept, &q_hover)) continue;
    // The same two ways as the round planner's descents: straight down, or up from a solution at the point.
    absl::StatusOr<std::vector<Eigen::VectorXd>> down =
        StraightLinePath(arm, q_hover, robot::TopDownToolPose(position, yaw), cartesian);
    if (down.ok() && accepted(down->back())) return true;
    Eigen::VectorXd q_point;
    if (!SolvesAt(arm, position, yaw, q_hover, accept, &q_point)) continue;
    absl::StatusOr<std::vector<Eigen::VectorXd>> up =
        StraightLinePath(arm, q_point, robot::TopDownToolPose(hover, yaw), cartesian);
    if (up.ok() && accepted(up->back())) return true;
  }
  return false;
}

absl::StatusOr<RelayPoint> FindRelayPoint(const cell::CellModel& cell, const RelayPointRequest& request,
                                          const RelayPointOptions& options, const RelayVerifyFn& verify) {
  const int num_arms = static_cast<int>(cell.arms().size());
  if (request.giver_arm < 0 || request.giver_arm >= num_arms || request.taker_arm < 0 ||
      request.taker_arm >= num_arms || request.giver_arm == request.taker_arm) {
    return absl::InvalidArgumentError(
        "relay request: giver_arm and taker_arm must be two different cell arms");
  }
  if (static_cast<int>(request.seeds.size()) != num_arms) {
    return absl::InvalidArgumentError(absl::StrCat("relay request: seeds must have one entry per cell arm (",
                                                   num_arms, "), got ", request.seeds.size()));
  }
  if (!request.accept.empty() && static_cast<int>(request.accept.size()) != num_arms) {
    return absl::InvalidArgumentError("relay request: accept must be empty or have one entry per cell arm");
  }
  if (!request.pick_position_m.allFinite() || !request.place_position_m.allFinite() ||
      !std::isfinite(request.pick_yaw_rad)) {
    return absl::InvalidArgumentError("relay request: non-finite pick or place pose");
  }
  if (!request.held_size_m.allFinite() || !(request.held_size_m.array() > 0.0).all()) {
    return absl::InvalidArgumentError("relay request: held_size_m must be finite and > 0");
  }
  if (!(options.grid_step_m >= 0.002) || !(options.clearance_m >= 0.0) ||
      !(options.approach_height_m > 0.0) || options.max_ik_candidates < 1 ||
      options.max_verify_failures < 1) {
    return absl::InvalidArgumentError(
        "relay options: grid_step_m >= 0.002, clearance_m >= 0, approach_height_m > 0, max_ik_candidates >= "
        "1, "
        "max_verify_failures >= 1");
  }

  // The object as it will rest at the relay: same yaw, same offset from the tool tip as at the pick.
  Footprint object;
  object.yaw_rad = request.pick_yaw_rad;
  object.half = 0.5 * request.held_size_m.head<2>();
  double height = request.held_size_m.z();
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // Object centre minus tool tip, xy.
  std::vector<Footprint> obstacles;
  // The picked object's box is the one enclosing its parts (a container is a floor and walls).
  const std::optional<robot::BoxObstacle> picked =
      request.pick_object_id.empty() ? std::nullopt
                                     : cell::EnclosingBox(request.obstacles, request.pick_object_id);
  if (picked.has_value()) {
    object = FootprintOf(*picked);
    offset = object.centre - request.pick_position_m.head<2>();
    height = picked->size_m.z();
  }
  for (const robot::BoxObstacle& box : request.obstacles) {
    if (!picked.has_value() || box.name != request.pick_object_id) obstacles.push_back(FootprintOf(box));
  }
  for (const robot::BoxObstacle& box : cell.StaticObstacles()) {
    if (box.name != cell.config().table.name) obstacles.push_back(FootprintOf(box));
  }
  Footprint grown = object;
  grown.half += Eigen::Vector2d::Constant(options.clearance_m);

  const cell::WorkspaceConfig& workspace = cell.config().workspace;
  const double release_z = TableTopZ(cell) + height;
  const Eigen::Vector2d pick = request.pick_position_m.head<2>();
  const Eigen::Vector2d place = request.place_position_m.head<2>();
  const Eigen::Vector2d middle = 0.5 * (pick + place);
  // (travel in mm, distance to the middle, grid index, point).
  std::vector<std::tuple<long, double, int, Eigen::Vector2d>> free_spots;
  const int nx =
      static_cast<int>(std::floor((workspace.x_max_m - workspace.x_min_m) / options.grid_step_m)) + 1;
  const int ny =
      static_cast<int>(std::floor((workspace.y_max_m - workspace.y_min_m) / options.grid_step_m)) + 1;
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const Eigen::Vector2d tip(workspace.x_min_m + ix * options.grid_step_m,
                                workspace.y_min_m + iy * options.grid_step_m);
      Footprint at = object;
      at.centre = tip + offset;
      if (!InsideWorkspace(workspace, at)) continue;
      Footprint grown_at = grown;
      grown_at.centre = at.centre;
      if (std::any_of(obstacles.begin(), obstacles.end(),
                      [&](const Footprint& obstacle) { return Overlap(grown_at, obstacle); })) {
        continue;
      }
      const double travel = (tip - pick).norm() + (place - tip).norm();
      free_spots.emplace_back(std::lround(travel * 1000.0), (tip - middle).norm(), ix * ny + iy, tip);
    }
  }
  std::sort(free_spots.begin(), free_spots.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a), std::get<2>(a)) <
           std::tie(std::get<0>(b), std::get<1>(b), std::get<2>(b));
  });

  auto accept_of = [&](int arm) {
    return request.accept.empty() ? robot::IkAcceptFn() : request.accept[arm];
  };
  int checked = 0;
  int reached = 0;
  for (const auto& [travel_mm, to_middle, index, tip] : free_spots) {
    if (checked >= options.max_ik_candidates || reached >= options.max_verify_failures) break;
    ++checked;
    const Eigen::Vector3d release(tip.x(), tip.y(), release_z);
    // The taker first: spots near the pick are the giver's and fail there.
    bool both = true;
    for (int arm : {request.taker_arm, request.giver_arm}) {
      both =
          both && ReachesTopDown(cell.arms()[arm], release, request.pick_yaw_rad, options.approach_height_m,
                                 request.seeds[arm], accept_of(arm), options.cartesian);
    }
    if (!both) continue;
    ++reached;
    RelayPoint point;
    point.release_position_m = release;
    point.yaw_rad = request.pick_yaw_rad;
    point.travel_m = (tip - pick).norm() + (place - tip).norm();
    point.candidates_checked = checked;
    if (verify && !verify(point)) continue;
    return point;
  }
  return absl::NotFoundError(absl::StrCat(
      "no relay point for a handoff from ", cell.arms()[request.giver_arm].name, " to ",
      cell.arms()[request.taker_arm].name, ": ", free_spots.size(), " free spots on the table (footprint + ",
      options.clearance_m, " m clear of ", obstacles.size(), " boxes, inside the workspace), ", checked,
      " IK-checked, ", reached, " reached by both arms at hover and release height",
      reached > 0 && verify ? " but none allowed the relay leg" : ""));
}

}  // namespace exs2d::coordinator
