#include "services/arm_gateway/backends/sim/test/sim_test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/mutex.h"
#include "common/cell/cell_config.h"
#include "common/robot/inverse_kinematics.h"
#include "common/robot/pose_utils.h"
#include "common/robot/robot_model.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"

namespace exs2d::arm_gateway::sim::testing {

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return root != nullptr ? absl::StrCat(root, "/", relative) : relative;
}


std::vector<double> UprightJoints() { return {0.0, -M_PI / 2, 0.0, -M_PI / 2, 0.0, 0.0}; }
std::vector<double> ReadyJoints() { return {0.0, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0.0}; }

absl::StatusOr<SimWorldConfig> DefaultCellConfig() {
  ASSIGN_OR_RETURN(cell::CellConfig cell, cell::LoadCellConfigFile(SourcePath("deploy/cells/sim_default.yaml")));
  ASSIGN_OR_RETURN(SimWorldConfig config, SimWorldConfigFromCell(cell));
  // Tests start upright, out of the camera's view; the cell's own home is the tool-down ready pose.
  for (SimArmSpec& arm : config.arms) arm.home_joints_rad = UprightJoints();
  return config;
}

SimObjectSpec MakeBlock(const std::string& id, double x_m, double y_m, double bottom_z_m, double size_m,
                        double mass_kg) {
  SimObjectSpec block;
  block.id = id;
  block.movable = true;
  SimBox box;
  box.size_m = Eigen::Vector3d::Constant(size_m);
  block.boxes.push_back(box);
  block.rgba = {1.0, 87.0 / 255.0, 89.0 / 255.0, 1.0};
  block.mass_kg = mass_kg;
  block.friction = 0.5;
  block.pose.position_m = Eigen::Vector3d(x_m, y_m, bottom_z_m + 0.5 * size_m);
  return block;
}

namespace {

// One arm's kinematics for the planner, built once per (URDF, links) and shared: parsing the URDF and building
// the IK for every call made the oracle replay spend most of its time in urdfdom.
struct ArmKinematics {
  std::shared_ptr<const robot::RobotModel> model;
  std::unique_ptr<robot::InverseKinematics> ik;
};

absl::StatusOr<std::shared_ptr<const ArmKinematics>> KinematicsFor(const SimArmSpec& spec) {
  static absl::Mutex mutex;
  static auto* cache = new std::map<std::string, std::shared_ptr<const ArmKinematics>>();
  const std::string key = absl::StrCat(spec.base_link, "\n", spec.tool_frame, "\n", spec.urdf_xml);
  absl::MutexLock lock(&mutex);
  auto it = cache->find(key);
  if (it != cache->end()) return it->second;
  robot::RobotModelOptions options;
  options.base_link = spec.base_link;
  options.tool_frame = spec.tool_frame;
  ASSIGN_OR_RETURN(std::unique_ptr<robot::RobotModel> model, robot::RobotModel::CreateFromUrdfString(spec.urdf_xml, options));
  auto kinematics = std::make_shared<ArmKinematics>();
  kinematics->model = std::move(model);
  // Few random restarts: the columns try several deterministic seeds, and an unreachable pose (the relay
  // search asks about many) should fail fast.
  robot::IkOptions ik_options;
  ik_options.random_restarts = 10;
  // The planner chooses among branches itself (FindColumn's seeds); the solution nearest the seed is the one
  // the seed converges to.
  ik_options.return_first_solution = true;
  ASSIGN_OR_RETURN(kinematics->ik, robot::InverseKinematics::Create(kinematics->model, ik_options));
  (*cache)[key] = kinematics;
  return std::shared_ptr<const ArmKinematics>(kinematics);
}

absl::StatusOr<const SimArmSpec*> FindArm(const SimWorldConfig& config, const std::string& arm) {
  for (const SimArmSpec& a : config.arms) {
    if (a.name == arm) return &a;
  }
  return absl::NotFoundError(absl::StrCat("arm: no arm '", arm, "'"));
}

Eigen::Isometry3d BaseInWorld(const SimArmSpec& spec) {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = spec.base_pose.position_m;
  base.linear() = spec.base_pose.orientation.toRotationMatrix();
  return base;
}

Eigen::VectorXd ToVector(const std::vector<double>& q) {
  return Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
}
std::vector<double> ToStd(const Eigen::VectorXd& q) { return std::vector<double>(q.data(), q.data() + q.size()); }

double MaxJointStep(const std::vector<double>& a, const std::vector<double>& b) {
  double step = 0.0;
  for (size_t j = 0; j < a.size() && j < b.size(); ++j) step = std::max(step, std::abs(a[j] - b[j]));
  return step;
}

// Elbow up: the other IK branch folds the upper arm down through the table near the base.
bool ElbowUp(const robot::RobotModel& model, const Eigen::VectorXd& q) {
  auto shoulder = model.LinkPose(q, "link2");
  auto elbow = model.LinkPose(q, "link3");
  return shoulder.ok() && elbow.ok() && elbow->translation().z() > shoulder->translation().z();
}

absl::StatusOr<std::vector<double>> SolveTopDown(const SimArmSpec& spec, const ArmKinematics& kinematics,
                                                 const Eigen::Vector3d& tip_world, double yaw_rad,
                                                 const std::vector<double>& seed) {
  const Eigen::Isometry3d target = BaseInWorld(spec).inverse() * robot::TopDownToolPose(tip_world, yaw_rad);
  const robot::RobotModel& model = *kinematics.model;
  absl::StatusOr<Eigen::VectorXd> q = kinematics.ik->Solve(
      target, ToVector(seed), {}, [&model](const Eigen::VectorXd& c) { return ElbowUp(model, c); });
  if (!q.ok()) {
    return absl::Status(q.status().code(), absl::StrFormat("%s: tool tip (%.3f, %.3f, %.3f) m, yaw %.2f rad: %s",
                                                           spec.name, tip_world.x(), tip_world.y(), tip_world.z(),
                                                           yaw_rad, q.status().message()));
  }
  return ToStd(*q);
}

// Largest joint change allowed between two IK solutions 2 cm apart on a vertical line: a normal step moves
// the joints by a few hundredths of a radian; more means IK jumped to another branch (e.g. a wrist flip),
// and the joint-space motion between them would sweep the wrist through whatever stands there.
constexpr double kColumnStepM = 0.02;
constexpr double kMaxColumnJointStepRad = 0.25;

// Branch-consistent joints along the vertical tool line above `low_tip` (tool down, yaw fixed): at the low
// point, then every kColumnStepM up to low + max_rise_m, each solved from the previous one. The climb stops
// where the next step jumps branch or leaves the reach (near the base a tall column runs into J4's limit);
// below min_rise_m that is a failure.
absl::StatusOr<std::vector<std::vector<double>>> SolveColumn(const SimArmSpec& spec, const ArmKinematics& kinematics,
                                                             const Eigen::Vector3d& low_tip, double yaw_rad,
                                                             double min_rise_m, double max_rise_m,
                                                             const std::vector<double>& seed) {
  std::vector<std::vector<double>> column;
  ASSIGN_OR_RETURN(std::vector<double> q, SolveTopDown(spec, kinematics, low_tip, yaw_rad, seed));
  column.push_back(q);
  const int steps = std::max(1, static_cast<int>(std::ceil(max_rise_m / kColumnStepM - 1e-9)));
  for (int i = 1; i <= steps; ++i) {
    const double rise = max_rise_m * i / steps;
    const Eigen::Vector3d tip = low_tip + Eigen::Vector3d(0.0, 0.0, rise);
    absl::StatusOr<std::vector<double>> next = SolveTopDown(spec, kinematics, tip, yaw_rad, column.back());
    absl::Status failure = next.status();
    if (next.ok() && MaxJointStep(*next, column.back()) > kMaxColumnJointStepRad) {
      failure = absl::NotFoundError(absl::StrCat("ik: the column above (", low_tip.x(), ", ", low_tip.y(),
                                                 ") changes IK branch at z = ", tip.z(), ": [",
                                                 absl::StrJoin(column.back(), ", "), "] -> [",
                                                 absl::StrJoin(*next, ", "), "]"));
    }
    if (!failure.ok()) {
      if (rise - max_rise_m / steps + 1e-9 >= min_rise_m) return column;
      return failure;
    }
    column.push_back(*std::move(next));
  }
  return column;
}

// Seeds tried for the low pose of a column, in order: the preferred one (if any), then the tool-down ready
// pose turned toward the target, its variants with the elbow more or less bent and with the wrist (J4..J6)
// flipped, and the ready pose itself. `toward_rad` is the J1 that turns the ready pose's tool toward the
// target.
std::vector<std::vector<double>> ColumnSeeds(const std::vector<double>& preferred, double toward_rad) {
  std::vector<std::vector<double>> seeds;
  if (!preferred.empty()) seeds.push_back(preferred);
  const std::vector<double> ready = ReadyJoints();
  seeds.push_back({toward_rad, ready[1], ready[2], ready[3], ready[4], ready[5]});
  seeds.push_back({toward_rad, -1.2, 1.9, -2.3, -M_PI / 2, 0.0});
  seeds.push_back({toward_rad, -0.7, 1.4, -2.3, -M_PI / 2, 0.0});
  seeds.push_back({toward_rad, -M_PI / 2, M_PI / 2, M_PI / 2, M_PI / 2, 0.0});
  seeds.push_back(ready);
  return seeds;
}

// The tallest column over the seeds (the first one that reaches max_rise_m).
absl::StatusOr<std::vector<std::vector<double>>> FindColumn(const SimArmSpec& spec, const ArmKinematics& kinematics,
                                                            const Eigen::Vector3d& low_tip, double yaw_rad,
                                                            double min_rise_m, double max_rise_m,
                                                            const std::vector<double>& preferred) {
  const Eigen::Vector3d in_base = BaseInWorld(spec).inverse() * low_tip;
  const Eigen::Vector3d ready_tip = kinematics.model->ToolPose(ToVector(ReadyJoints())).translation();
  const double toward = std::remainder(std::atan2(in_base.y(), in_base.x()) - std::atan2(ready_tip.y(), ready_tip.x()) +
                                           ReadyJoints()[0],
                                       2.0 * M_PI);
  absl::Status last = absl::NotFoundError("ik: no seed");
  std::vector<std::vector<double>> best;
  const size_t full = static_cast<size_t>(std::max(1, static_cast<int>(std::ceil(max_rise_m / kColumnStepM - 1e-9)))) + 1;
  for (const std::vector<double>& seed : ColumnSeeds(preferred, toward)) {
    absl::StatusOr<std::vector<std::vector<double>>> column =
        SolveColumn(spec, kinematics, low_tip, yaw_rad, min_rise_m, max_rise_m, seed);
    if (!column.ok()) {
      last = column.status();
      continue;
    }
    if (column->size() > best.size()) best = *std::move(column);
    if (best.size() >= full) break;
  }
  if (best.empty()) return last;
  return best;
}

// Joint-space transit from a to b at the transit height: the straight joint line between two high poses
// can dip toward the table; where the tool tip drops more than `allowed_dip_m` below the lower end, a
// midpoint solved at the transit height is inserted (recursively, a few levels).
absl::Status AppendTransit(const SimArmSpec& spec, const ArmKinematics& kinematics, const std::vector<double>& a,
                           const std::vector<double>& b, double yaw_a, double yaw_b, double allowed_dip_m, int depth,
                           std::vector<std::vector<double>>* out) {
  const Eigen::Isometry3d base = BaseInWorld(spec);
  const Eigen::Vector3d tip_a = base * kinematics.model->ToolPose(ToVector(a)).translation();
  const Eigen::Vector3d tip_b = base * kinematics.model->ToolPose(ToVector(b)).translation();
  const double floor_z = std::min(tip_a.z(), tip_b.z()) - allowed_dip_m;
  bool dips = false;
  for (int i = 1; i < 16 && !dips; ++i) {
    const Eigen::VectorXd q = ToVector(a) + (ToVector(b) - ToVector(a)) * (i / 16.0);
    dips = (base * kinematics.model->ToolPose(q).translation()).z() < floor_z;
  }
  if (!dips || depth == 0) {
    if (dips) return absl::NotFoundError("ik: the transit dips below the transit height");
    out->push_back(b);
    return absl::OkStatus();
  }
  const Eigen::Vector3d mid_tip(0.5 * (tip_a.x() + tip_b.x()), 0.5 * (tip_a.y() + tip_b.y()), std::max(tip_a.z(), tip_b.z()));
  const double mid_yaw = yaw_a + 0.5 * std::remainder(yaw_b - yaw_a, 2.0 * M_PI);
  const std::vector<double> guess = ToStd(0.5 * (ToVector(a) + ToVector(b)));
  ASSIGN_OR_RETURN(std::vector<double> mid, SolveTopDown(spec, kinematics, mid_tip, mid_yaw, guess));
  RETURN_IF_ERROR(AppendTransit(spec, kinematics, a, mid, yaw_a, mid_yaw, allowed_dip_m, depth - 1, out));
  return AppendTransit(spec, kinematics, mid, b, mid_yaw, yaw_b, allowed_dip_m, depth - 1, out);
}

}  // namespace

absl::StatusOr<std::vector<double>> TopDownIk(const SimWorldConfig& config, const std::string& arm,
                                              const Eigen::Vector3d& tip_world, double yaw_rad,
                                              const std::vector<double>& seed) {
  ASSIGN_OR_RETURN(const SimArmSpec* spec, FindArm(config, arm));
  ASSIGN_OR_RETURN(std::shared_ptr<const ArmKinematics> kinematics, KinematicsFor(*spec));
  return SolveTopDown(*spec, *kinematics, tip_world, yaw_rad, seed);
}

absl::StatusOr<PickPlacePlan> MakePickPlace(const SimWorldConfig& config, const std::string& arm,
                                            const std::vector<double>& start, const Eigen::Vector3d& pick_tip,
                                            const Eigen::Vector3d& place_tip, const PickPlaceOptions& options) {
  ASSIGN_OR_RETURN(const SimArmSpec* spec, FindArm(config, arm));
  ASSIGN_OR_RETURN(std::shared_ptr<const ArmKinematics> kinematics, KinematicsFor(*spec));
  const double approach = options.approach_height_m;
  // Transit high: joint-space interpolation between two low poses far apart dips toward the table.
  const double transit = std::max(options.transit_height_m, approach);
  // One IK branch per column (pick, place): solved bottom-up from the tool-down ready pose, so that the
  // straight descent and ascent never flip the wrist through the objects.
  // Each column climbs to the transit height where the arm can (at least to the approach height).
  const double pick_rise = std::max(transit - pick_tip.z(), approach);
  const double place_rise = std::max(transit - place_tip.z(), approach);
  ASSIGN_OR_RETURN(std::vector<std::vector<double>> pick_column,
                   FindColumn(*spec, *kinematics, pick_tip, options.pick_yaw_rad, 0.5 * approach, pick_rise, {}));
  ASSIGN_OR_RETURN(std::vector<std::vector<double>> place_column,
                   FindColumn(*spec, *kinematics, place_tip, options.place_yaw_rad, 0.5 * approach, place_rise,
                              pick_column.back()));
  // Column index of the approach height (approach_height_m above the point).
  auto approach_index = [&](const std::vector<std::vector<double>>& column, double rise) {
    const int full_steps = std::max(1, static_cast<int>(std::ceil(rise / kColumnStepM - 1e-9)));
    const int top = static_cast<int>(column.size()) - 1;
    return std::clamp(static_cast<int>(std::lround(approach / rise * full_steps)), 1, top);
  };
  const int pick_approach = approach_index(pick_column, pick_rise);
  const int place_approach = approach_index(place_column, place_rise);
  std::vector<std::vector<double>> transit_points;
  RETURN_IF_ERROR(AppendTransit(*spec, *kinematics, pick_column.back(), place_column.back(), options.pick_yaw_rad,
                                options.place_yaw_rad, 0.03, 3, &transit_points));

  // Segment times: the nominal ones, stretched so that no joint exceeds 80% of its speed limit.
  const Eigen::VectorXd vmax = kinematics->model->max_velocities();
  PickPlacePlan plan;
  plan.trajectory.arm = arm;
  double t = 0.0;
  auto add = [&](const std::vector<double>& q, double nominal_dt) {
    double dt = nominal_dt;
    if (!plan.trajectory.waypoints.empty()) {
      const std::vector<double>& prev = plan.trajectory.waypoints.back().positions_rad;
      for (size_t j = 0; j < q.size() && static_cast<Eigen::Index>(j) < vmax.size(); ++j) {
        if (vmax[j] > 0.0) dt = std::max(dt, std::abs(q[j] - prev[j]) / (0.8 * vmax[j]));
      }
    }
    t += dt;
    plan.trajectory.waypoints.push_back({t, q});
  };
  // A column walked from index `from` to `to` (either direction) over `duration_s` in about 4 cm steps.
  auto walk = [&](const std::vector<std::vector<double>>& column, int from, int to, double duration_s) {
    const int n = std::abs(to - from);
    if (n == 0) return;
    const int stride = 2;
    const int dir = to > from ? 1 : -1;
    for (int i = from + dir * stride;; i += dir * stride) {
      const bool last = dir > 0 ? i >= to : i <= to;
      const int index = last ? to : i;
      add(column[index], duration_s * stride / n);
      if (last) break;
    }
  };
  const int pick_top = static_cast<int>(pick_column.size()) - 1;
  const int place_top = static_cast<int>(place_column.size()) - 1;
  const double segment = options.segment_s;
  // Into and out of each column from its top, never diagonally through the objects around it.
  add(start, 1e-3);
  add(pick_column[pick_top], 1.5 * segment);
  walk(pick_column, pick_top, pick_approach, 0.5 * segment);
  walk(pick_column, pick_approach, 0, segment);
  add(pick_column[0], 0.3);  // dwell: the cup rests on the object when suction turns on
  plan.suction.push_back({t - 0.2, arm, true});
  walk(pick_column, 0, pick_approach, segment);
  walk(pick_column, pick_approach, pick_top, 0.5 * segment);
  const double transit_each = 1.5 * segment / static_cast<double>(transit_points.size());
  for (const std::vector<double>& q : transit_points) add(q, transit_each);
  walk(place_column, place_top, place_approach, 0.5 * segment);
  walk(place_column, place_approach, 0, segment);
  add(place_column[0], 0.3);
  plan.release_time_s = t - 0.2;
  plan.suction.push_back({plan.release_time_s, arm, false});
  walk(place_column, 0, place_approach, segment);
  if (options.return_to_start) {
    walk(place_column, place_approach, place_top, 0.5 * segment);
    add(start, 1.5 * segment);
  }
  return plan;
}

}  // namespace exs2d::arm_gateway::sim::testing
