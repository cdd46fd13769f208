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
  return CellConfigFromFile("deploy/cells/sim_default.yaml");
}

absl::StatusOr<SimWorldConfig> GripperCellConfig() {
  return CellConfigFromFile("deploy/cells/sim_gripper.yaml");
}

absl::StatusOr<SimWorldConfig> CellConfigFromFile(const std::string& relative_path) {
  ASSIGN_OR_RETURN(cell::CellConfig cell, cell::LoadCellConfigFile(SourcePath(relative_path)));
  ASSIGN_OR_RETURN(SimWorldConfig config, SimWorldConfigFromCell(cell));
  // Tests start upright, out of the camera's view; the cell's own home is the tool-down ready pose.
  for (SimArmSpec& arm : config.arms) arm.park_joints_rad = UprightJoints();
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

absl::StatusOr<DualCarryPlan> MakeDualCarry(const SimWorldConfig& config, const std::vector<CarryLeg>& legs,
                                            double lift_m, double segment_s, double arc_height_m) {
  if (legs.size() != 2) return absl::InvalidArgumentError("legs: a carry needs exactly two arms");
  if (legs[0].arm == legs[1].arm) return absl::InvalidArgumentError("legs: the two legs name the same arm");
  const Eigen::Vector3d pick_span = legs[1].pick_tip - legs[0].pick_tip;
  const Eigen::Vector3d place_span = legs[1].place_tip - legs[0].place_tip;
  if (std::abs(pick_span.norm() - place_span.norm()) > 1e-3) {
    return absl::InvalidArgumentError(
        absl::StrFormat("legs: the grip points are %.4f m apart at the pick but %.4f m at the place",
                        pick_span.norm(), place_span.norm()));
  }
  struct Leg {
    const SimArmSpec* spec = nullptr;
    std::shared_ptr<const ArmKinematics> kinematics;
    std::vector<std::vector<double>> pick_column, place_column, carry;
  };
  std::vector<Leg> plan_legs(2);
  const int column_steps = std::max(1, static_cast<int>(std::ceil(lift_m / kColumnStepM - 1e-9)));
  // The carry: the midpoint of the two tips on a straight line, the pair turning about it.
  const Eigen::Vector3d lift(0.0, 0.0, lift_m);
  const Eigen::Vector3d mid_pick = 0.5 * (legs[0].pick_tip + legs[1].pick_tip) + lift;
  const Eigen::Vector3d mid_place = 0.5 * (legs[0].place_tip + legs[1].place_tip) + lift;
  const double turn = std::remainder(
      std::atan2(place_span.y(), place_span.x()) - std::atan2(pick_span.y(), pick_span.x()), 2.0 * M_PI);
  const int carry_steps =
      std::max(2, static_cast<int>(std::ceil(std::max((mid_place - mid_pick).norm() + 2.0 * arc_height_m,
                                                      0.5 * pick_span.norm() * std::abs(turn)) /
                                             0.01)));
  for (int k = 0; k < 2; ++k) {
    Leg& leg = plan_legs[k];
    ASSIGN_OR_RETURN(leg.spec, FindArm(config, legs[k].arm));
    ASSIGN_OR_RETURN(leg.kinematics, KinematicsFor(*leg.spec));
    const Eigen::Vector3d base = leg.spec->base_pose.position_m;
    auto bearing = [&](const Eigen::Vector3d& tip) {
      return std::atan2(tip.y() - base.y(), tip.x() - base.x());
    };
    const Eigen::Vector3d arm_offset = (k == 0 ? -0.5 : 0.5) * pick_span;
    auto tip_at = [&](double s_i) {
      return Eigen::Vector3d(mid_pick + s_i * (mid_place - mid_pick) +
                             Eigen::AngleAxisd(s_i * turn, Eigen::Vector3d::UnitZ()) * arm_offset +
                             Eigen::Vector3d(0.0, 0.0, arc_height_m * std::sin(M_PI * s_i)));
    };
    std::vector<double> yaw_offsets = {0.0, M_PI / 2, -M_PI / 2, M_PI};
    if (!legs[k].free_yaw) yaw_offsets = {0.0};
    absl::Status last = absl::NotFoundError("no yaw tried");
    for (double offset : yaw_offsets) {
      auto yaw_at = [&](double s_i, const Eigen::Vector3d& tip) {
        if (legs[k].free_yaw) return bearing(tip) + offset;
        return legs[k].pick_yaw_rad +
               s_i * std::remainder(legs[k].place_yaw_rad - legs[k].pick_yaw_rad, 2.0 * M_PI);
      };
      auto attempt = [&](const std::vector<double>& seed) -> absl::Status {
        leg.carry.clear();
        ASSIGN_OR_RETURN(leg.pick_column, SolveColumn(*leg.spec, *leg.kinematics, legs[k].pick_tip,
                                                      yaw_at(0.0, legs[k].pick_tip), lift_m, lift_m, seed));
        if (static_cast<int>(leg.pick_column.size()) != column_steps + 1) {
          return absl::NotFoundError(
              absl::StrCat(legs[k].arm, ": the pick column does not reach the lift height"));
        }
        std::vector<double> previous = leg.pick_column.back();
        for (int i = 1; i <= carry_steps; ++i) {
          const double s_i = static_cast<double>(i) / carry_steps;
          const Eigen::Vector3d tip = tip_at(s_i);
          ASSIGN_OR_RETURN(std::vector<double> q,
                           SolveTopDown(*leg.spec, *leg.kinematics, tip, yaw_at(s_i, tip), previous));
          if (MaxJointStep(q, previous) > kMaxColumnJointStepRad) {
            return absl::NotFoundError(
                absl::StrFormat("%s: the carry changes IK branch at (%.3f, %.3f, %.3f) m, step %d "
                                "of %d, yaw offset %.2f: [%s] -> [%s]",
                                legs[k].arm, tip.x(), tip.y(), tip.z(), i, carry_steps, offset,
                                absl::StrJoin(previous, ", "), absl::StrJoin(q, ", ")));
          }
          leg.carry.push_back(q);
          previous = std::move(q);
        }
        // The place column, bottom-up from the carry's end branch.
        ASSIGN_OR_RETURN(leg.place_column,
                         FindColumn(*leg.spec, *leg.kinematics, legs[k].place_tip,
                                    yaw_at(1.0, legs[k].place_tip), lift_m, lift_m, leg.carry.back()));
        if (static_cast<int>(leg.place_column.size()) != column_steps + 1 ||
            MaxJointStep(leg.place_column.back(), leg.carry.back()) > kMaxColumnJointStepRad) {
          return absl::NotFoundError(absl::StrCat(legs[k].arm, ": no place column on the carry's IK branch"));
        }
        return absl::OkStatus();
      };
      // Every seed of the pick column: the branch it starts on must last through the carry and the place.
      const Eigen::Vector3d in_base = BaseInWorld(*leg.spec).inverse() * legs[k].pick_tip;
      const Eigen::Vector3d ready_tip =
          leg.kinematics->model->ToolPose(ToVector(ReadyJoints())).translation();
      const double toward = std::remainder(
          std::atan2(in_base.y(), in_base.x()) - std::atan2(ready_tip.y(), ready_tip.x()) + ReadyJoints()[0],
          2.0 * M_PI);
      for (const std::vector<double>& seed : ColumnSeeds({}, toward)) {
        last = attempt(seed);
        if (last.ok()) break;
      }
      if (last.ok()) break;
    }
    RETURN_IF_ERROR(last);
  }

  DualCarryPlan plan;
  plan.trajectories.resize(2);
  for (int k = 0; k < 2; ++k) plan.trajectories[k].arm = legs[k].arm;
  double t = 0.0;
  // One shared waypoint: the segment lasts as long as the slower arm needs.
  auto add = [&](const std::vector<double>& q0, const std::vector<double>& q1, double nominal_dt) {
    double dt = nominal_dt;
    const std::vector<double>* q[2] = {&q0, &q1};
    for (int k = 0; k < 2; ++k) {
      const Eigen::VectorXd vmax = plan_legs[k].kinematics->model->max_velocities();
      if (plan.trajectories[k].waypoints.empty()) continue;
      const std::vector<double>& prev = plan.trajectories[k].waypoints.back().positions_rad;
      for (size_t j = 0; j < q[k]->size() && static_cast<Eigen::Index>(j) < vmax.size(); ++j) {
        if (vmax[j] > 0.0) dt = std::max(dt, std::abs((*q[k])[j] - prev[j]) / (0.8 * vmax[j]));
      }
    }
    t += dt;
    for (int k = 0; k < 2; ++k) plan.trajectories[k].waypoints.push_back({t, *q[k]});
  };
  auto column_walk = [&](bool pick, int from, int to, double duration_s) {
    const int n = std::abs(to - from);
    const int dir = to > from ? 1 : -1;
    for (int i = from + dir; n > 0; i += dir) {
      add((pick ? plan_legs[0].pick_column : plan_legs[0].place_column)[i],
          (pick ? plan_legs[1].pick_column : plan_legs[1].place_column)[i], duration_s / n);
      if (i == to) break;
    }
  };
  add(legs[0].start, legs[1].start, 1e-3);
  add(plan_legs[0].pick_column.back(), plan_legs[1].pick_column.back(), 1.5 * segment_s);
  column_walk(true, column_steps, 0, segment_s);
  add(plan_legs[0].pick_column[0], plan_legs[1].pick_column[0], 0.3);  // dwell: both cups rest on their grips
  plan.grasp_time_s = t - 0.2;
  column_walk(true, 0, column_steps, segment_s);
  for (int i = 0; i < carry_steps; ++i)
    add(plan_legs[0].carry[i], plan_legs[1].carry[i], 2.0 * segment_s / carry_steps);
  column_walk(false, column_steps, 0, segment_s);
  add(plan_legs[0].place_column[0], plan_legs[1].place_column[0], 0.3);
  plan.release_time_s = t - 0.2;
  column_walk(false, 0, column_steps, segment_s);
  add(legs[0].start, legs[1].start, 1.5 * segment_s);
  for (int k = 0; k < 2; ++k) {
    plan.suction.push_back({plan.grasp_time_s, legs[k].arm, true});
    plan.suction.push_back({plan.release_time_s, legs[k].arm, false});
  }
  return plan;
}

}  // namespace exs2d::arm_gateway::sim::testing
