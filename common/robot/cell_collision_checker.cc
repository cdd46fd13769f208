#include "common/robot/cell_collision_checker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "common/robot/shape_distance.h"
#include "fcl/geometry/shape/box.h"
#include "fcl/narrowphase/collision.h"

namespace exs2d::robot {
namespace {

using internal::SegmentSegmentSquaredDistance;

// Upper bounds for the per-query stack buffers (no allocation on the hot path).
constexpr int kMaxShapes = 128;
constexpr int kMaxBodies = 32;
constexpr int kMaxArms = 8;

bool IsFinitePose(const Eigen::Isometry3d& pose) { return pose.matrix().allFinite(); }

}  // namespace

struct CellCollisionChecker::ArmEntry {
  std::string name;
  std::shared_ptr<const ArmCollisionModel> model;
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  int joint_offset = 0;
  int dof = 0;
  int first_shape = 0;  // Global index of the first arm shape.
  int num_shapes = 0;   // Arm shapes plus the held object, if any.
  int held_shape = -1;  // Global index of the held object's shape, or -1.
  std::string held_name;  // HeldObject::name of that object.
  // cos of the held object's max_tool_tilt_rad; below -1 (never binding) without one.
  double min_carry_down_cos = -2.0;
};

struct CellCollisionChecker::ShapeEntry {
  int arm = 0;
  int body = 0;                 // Body of the arm carrying the shape (held object: the tool body).
  bool is_capsule = true;
  bool is_held = false;
  Eigen::Isometry3d in_body = Eigen::Isometry3d::Identity();
  double radius = 0.0;
  double half_length = 0.0;
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  double bounding_radius = 0.0;
  std::shared_ptr<const fcl::CollisionGeometry<double>> geometry;
  std::string name;             // For reports.
  // The unpadded shape, for pairs within one arm (same field names, so the narrow phase takes either).
  struct Unpadded {
    bool is_capsule = true;
    double radius = 0.0;
    double bounding_radius = 0.0;
    std::shared_ptr<const fcl::CollisionGeometry<double>> geometry;
  } unpadded;
};

struct CellCollisionChecker::BoxEntry {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d inverse_pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d world_aabb;
  std::shared_ptr<const fcl::CollisionGeometry<double>> geometry;
  uint32_t touching_arms = 0;  // Bit a: arm a's shapes are not tested against this box.
};

struct CellCollisionChecker::WorldShapes {
  std::array<Eigen::Isometry3d, kMaxShapes> pose;
  std::array<Eigen::Vector3d, kMaxShapes> half_axis;  // Capsule: half core segment in the world frame.
  std::array<Eigen::AlignedBox3d, kMaxArms> arm_aabb;  // Union of the bounding spheres of an arm's shapes.
  std::array<Eigen::Vector3d, kMaxArms> tool_tip;      // World; only computed with a tool envelope.
  std::array<double, kMaxArms> tool_down_cos;          // -(tool z).z in the world; only with a tilt limit.
};

CellCollisionChecker::CellCollisionChecker() = default;
CellCollisionChecker::~CellCollisionChecker() = default;

int CellCollisionChecker::num_arms() const { return static_cast<int>(arms_.size()); }
const std::string& CellCollisionChecker::arm_name(int arm) const { return arms_[arm].name; }
int CellCollisionChecker::joint_offset(int arm) const { return arms_[arm].joint_offset; }

absl::StatusOr<std::unique_ptr<CellCollisionChecker>> CellCollisionChecker::Create(
    std::vector<ArmPlacement> arms, std::vector<BoxObstacle> environment, const CollisionCheckerOptions& options) {
  if (arms.empty()) return absl::InvalidArgumentError("arms: at least one arm is required");
  if (static_cast<int>(arms.size()) > kMaxArms) {
    return absl::InvalidArgumentError(absl::StrCat("arms: at most ", kMaxArms, " arms are supported"));
  }
  auto checker = std::unique_ptr<CellCollisionChecker>(new CellCollisionChecker());
  checker->options_ = options;
  std::set<std::string> names;
  for (size_t a = 0; a < arms.size(); ++a) {
    ArmPlacement& placement = arms[a];
    const std::string where = absl::StrCat("arms[", a, "]");
    if (placement.name.empty()) return absl::InvalidArgumentError(absl::StrCat(where, ".name: must not be empty"));
    if (!names.insert(placement.name).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".name: duplicate arm name '", placement.name, "'"));
    }
    if (placement.model == nullptr) return absl::InvalidArgumentError(absl::StrCat(where, ".model: is null"));
    if (!IsFinitePose(placement.base_in_world)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".base_in_world: not finite"));
    }
    const RobotModel& robot = placement.model->robot();
    if (robot.num_bodies() > kMaxBodies) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": more than ", kMaxBodies - 1, " joints"));
    }
    ArmEntry entry;
    entry.name = placement.name;
    entry.model = placement.model;
    entry.base_in_world = placement.base_in_world;
    entry.joint_offset = checker->total_dof_;
    entry.dof = robot.dof();
    entry.first_shape = static_cast<int>(checker->shapes_.size());
    for (const ArmCollisionModel::Shape& source : placement.model->shapes()) {
      ShapeEntry shape;
      shape.arm = static_cast<int>(a);
      shape.body = source.body;
      shape.is_capsule = source.type == ShapeType::kCapsule;
      shape.in_body = source.in_body;
      shape.radius = source.radius;
      shape.half_length = source.half_length;
      shape.half_extents = source.half_extents;
      shape.bounding_radius = source.bounding_radius;
      shape.geometry = source.geometry;
      shape.unpadded = {shape.is_capsule, source.self_radius, source.self_bounding_radius, source.self_geometry};
      shape.name = absl::StrCat(placement.name, "/", source.link_name);
      checker->shapes_.push_back(std::move(shape));
    }
    if (placement.held_object.has_value()) {
      const HeldObject& held = *placement.held_object;
      if (!held.size_m.allFinite() || !(held.size_m.array() > 0.0).all()) {
        return absl::InvalidArgumentError(absl::StrCat(where, ".held_object.size_m: each size must be > 0"));
      }
      if (!IsFinitePose(held.box_in_tool)) {
        return absl::InvalidArgumentError(absl::StrCat(where, ".held_object.box_in_tool: not finite"));
      }
      ShapeEntry shape;
      shape.arm = static_cast<int>(a);
      shape.body = robot.tool_body();
      shape.is_capsule = false;
      shape.is_held = true;
      shape.in_body = robot.tool_in_last_body() * held.box_in_tool;
      shape.half_extents = held.size_m / 2.0;
      shape.bounding_radius = shape.half_extents.norm();
      shape.geometry = std::make_shared<fcl::Boxd>(held.size_m.x(), held.size_m.y(), held.size_m.z());
      shape.unpadded = {false, 0.0, shape.bounding_radius, shape.geometry};
      shape.name = HeldBodyName(placement.name, held.name);
      entry.held_shape = static_cast<int>(checker->shapes_.size());
      entry.held_name = held.name;
      checker->shapes_.push_back(std::move(shape));
      if (held.max_tool_tilt_rad.has_value()) {
        const double limit = *held.max_tool_tilt_rad;
        if (!(limit > 0.0 && limit <= M_PI)) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ".held_object.max_tool_tilt_rad: must be in (0, pi]"));
        }
        entry.min_carry_down_cos = std::cos(limit);
      }
    }
    entry.num_shapes = static_cast<int>(checker->shapes_.size()) - entry.first_shape;
    checker->total_dof_ += entry.dof;
    checker->arms_.push_back(std::move(entry));
  }
  checker->total_shapes_ = static_cast<int>(checker->shapes_.size());
  if (checker->total_shapes_ > kMaxShapes) {
    return absl::InvalidArgumentError(
        absl::StrCat("arms: ", checker->total_shapes_, " collision shapes, at most ", kMaxShapes, " supported"));
  }

  for (size_t b = 0; b < environment.size(); ++b) {
    const BoxObstacle& box = environment[b];
    const std::string where = absl::StrCat("environment[", b, "] ('", box.name, "')");
    if (!box.size_m.allFinite() || !(box.size_m.array() > 0.0).all()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".size_m: each size must be > 0"));
    }
    if (!IsFinitePose(box.pose_in_world)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".pose_in_world: not finite"));
    }
    BoxEntry entry;
    entry.pose = box.pose_in_world;
    entry.pose.linear() = Eigen::Quaterniond(box.pose_in_world.linear()).normalized().toRotationMatrix();
    entry.inverse_pose = entry.pose.inverse();
    entry.half_extents = box.size_m / 2.0;
    const Eigen::Vector3d world_half = entry.pose.linear().cwiseAbs() * entry.half_extents;
    entry.world_aabb = Eigen::AlignedBox3d(entry.pose.translation() - world_half,
                                           entry.pose.translation() + world_half);
    entry.geometry = std::make_shared<fcl::Boxd>(box.size_m.x(), box.size_m.y(), box.size_m.z());
    for (const std::string& arm_name : box.touching_arms) {
      auto arm = std::find_if(checker->arms_.begin(), checker->arms_.end(),
                              [&](const ArmEntry& a) { return a.name == arm_name; });
      if (arm == checker->arms_.end()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ".touching_arms: unknown arm '", arm_name, "'"));
      }
      entry.touching_arms |= 1u << static_cast<uint32_t>(arm - checker->arms_.begin());
    }
    checker->boxes_.push_back(std::move(entry));
  }
  checker->environment_ = std::move(environment);

  // Pair lists, fixed for the checker's lifetime.
  for (const ArmEntry& arm : checker->arms_) {
    const int tool_body = arm.model->robot().tool_body();
    for (const auto& [i, j] : arm.model->self_pairs()) {
      checker->self_pairs_.emplace_back(arm.first_shape + i, arm.first_shape + j);
    }
    for (int s = arm.first_shape; s < arm.first_shape + arm.num_shapes; ++s) {
      const ShapeEntry& shape = checker->shapes_[s];
      if (shape.is_held) {
        for (int t = arm.first_shape; t < arm.first_shape + arm.num_shapes; ++t) {
          if (t != s && checker->shapes_[t].body != tool_body) checker->self_pairs_.emplace_back(t, s);
        }
      }
      // The base body stands on the table by construction.
      if (shape.body != 0) checker->environment_shapes_.push_back(s);
    }
  }
  for (size_t a = 0; a < checker->arms_.size(); ++a) {
    for (size_t b = a + 1; b < checker->arms_.size(); ++b) {
      const ArmEntry& first = checker->arms_[a];
      const ArmEntry& second = checker->arms_[b];
      // One object held by both arms (the same held name: a tray by both handles) is one body: its two
      // copies never collide with each other, nor one copy with the other holder's tool that grips it.
      const bool jointly_held = first.held_shape >= 0 && second.held_shape >= 0 && !first.held_name.empty() &&
                                first.held_name == second.held_name;
      const int first_tool = first.model->robot().tool_body();
      const int second_tool = second.model->robot().tool_body();
      for (int s = first.first_shape; s < first.first_shape + first.num_shapes; ++s) {
        for (int t = second.first_shape; t < second.first_shape + second.num_shapes; ++t) {
          if (jointly_held && ((s == first.held_shape && checker->shapes_[t].body == second_tool) ||
                               (t == second.held_shape && checker->shapes_[s].body == first_tool))) {
            continue;
          }
          checker->arm_arm_pairs_.emplace_back(s, t);
        }
      }
    }
  }
  return checker;
}

void CellCollisionChecker::ComputeWorldShapes(const double* state, WorldShapes* out) const {
  std::array<Eigen::Isometry3d, kMaxBodies> bodies;
  for (size_t a = 0; a < arms_.size(); ++a) {
    const ArmEntry& arm = arms_[a];
    const RobotModel& robot = arm.model->robot();
    robot.ComputeBodyPoses(state + arm.joint_offset, bodies.data());
    if (options_.tool_envelope.has_value()) {
      out->tool_tip[a] = arm.base_in_world * (bodies[robot.tool_body()] * robot.tool_in_last_body().translation());
    }
    if (arm.min_carry_down_cos > -1.0) {
      out->tool_down_cos[a] = ToolDownCosine(arm.base_in_world.linear() * bodies[robot.tool_body()].linear() *
                                             robot.tool_in_last_body().linear());
    }
    Eigen::AlignedBox3d& aabb = out->arm_aabb[a];
    aabb.setEmpty();
    for (int s = arm.first_shape; s < arm.first_shape + arm.num_shapes; ++s) {
      const ShapeEntry& shape = shapes_[s];
      Eigen::Isometry3d& pose = out->pose[s];
      pose = arm.base_in_world * bodies[shape.body] * shape.in_body;
      if (shape.is_capsule) out->half_axis[s] = pose.linear().col(2) * shape.half_length;
      const Eigen::Vector3d extent = Eigen::Vector3d::Constant(shape.bounding_radius);
      aabb.extend(pose.translation() - extent);
      aabb.extend(pose.translation() + extent);
    }
  }
}

namespace {

// Exact-or-FCL narrow phase between two arm shapes (capsule pairs analytically).
template <typename ShapeEntryT>
bool ShapesCollide(const ShapeEntryT& a, const Eigen::Isometry3d& pose_a, const Eigen::Vector3d& axis_a,
                   const ShapeEntryT& b, const Eigen::Isometry3d& pose_b, const Eigen::Vector3d& axis_b) {
  const double reach = a.bounding_radius + b.bounding_radius;
  if ((pose_a.translation() - pose_b.translation()).squaredNorm() > reach * reach) return false;
  if (a.is_capsule && b.is_capsule) {
    const double limit = a.radius + b.radius;
    return SegmentSegmentSquaredDistance(pose_a.translation() - axis_a, pose_a.translation() + axis_a,
                                         pose_b.translation() - axis_b, pose_b.translation() + axis_b) <=
           limit * limit;
  }
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(a.geometry.get(), pose_a, b.geometry.get(), pose_b, request, result) > 0;
}

// Conservative separation tests of a shape against a box before FCL: sphere vs the box, then the shape's
// extent along the box axes (exact separating-axis test on the three box face normals).
template <typename ShapeEntryT, typename BoxEntryT>
bool ShapeMayTouchBox(const ShapeEntryT& shape, const Eigen::Isometry3d& pose, const Eigen::Vector3d& axis,
                      const BoxEntryT& box) {
  const Eigen::Vector3d center = box.inverse_pose * pose.translation();
  const Eigen::Vector3d outside = (center.cwiseAbs() - box.half_extents).cwiseMax(0.0);
  if (outside.squaredNorm() > shape.bounding_radius * shape.bounding_radius) return false;
  Eigen::Vector3d extent;
  if (shape.is_capsule) {
    extent = (box.inverse_pose.linear() * axis).cwiseAbs() + Eigen::Vector3d::Constant(shape.radius);
  } else {
    extent = (box.inverse_pose.linear() * pose.linear()).cwiseAbs() * shape.half_extents;
  }
  return ((center.cwiseAbs() - extent).array() <= box.half_extents.array()).all();
}

}  // namespace

template <typename OnCollision>
bool CellCollisionChecker::RunCollisionPairs(const WorldShapes& world, OnCollision&& on_collision) const {
  bool free = true;
  if (options_.tool_envelope.has_value()) {
    const Eigen::AlignedBox3d& envelope = *options_.tool_envelope;
    for (size_t a = 0; a < arms_.size(); ++a) {
      // contains() is false for a NaN tip.
      if (!(envelope.contains(world.tool_tip[a]))) {
        free = false;
        if (!on_collision(static_cast<int>(a), -1, PairKind::kEnvelope)) return false;
      }
    }
  }
  for (size_t a = 0; a < arms_.size(); ++a) {
    if (arms_[a].min_carry_down_cos > -1.0 && !(world.tool_down_cos[a] >= arms_[a].min_carry_down_cos)) {
      free = false;
      if (!on_collision(static_cast<int>(a), -1, PairKind::kCarryTilt)) return false;
    }
  }
  if (options_.check_self) {
    for (const auto& [i, j] : self_pairs_) {
      if (ShapesCollide(shapes_[i].unpadded, world.pose[i], world.half_axis[i], shapes_[j].unpadded, world.pose[j],
                        world.half_axis[j])) {
        free = false;
        if (!on_collision(i, j, PairKind::kShapes)) return false;
      }
    }
  }
  if (options_.check_arm_arm && arms_.size() > 1) {
    for (const auto& [i, j] : arm_arm_pairs_) {
      if (!world.arm_aabb[shapes_[i].arm].intersects(world.arm_aabb[shapes_[j].arm])) continue;
      if (ShapesCollide(shapes_[i], world.pose[i], world.half_axis[i], shapes_[j], world.pose[j],
                        world.half_axis[j])) {
        free = false;
        if (!on_collision(i, j, PairKind::kShapes)) return false;
      }
    }
  }
  if (options_.check_environment) {
    for (size_t b = 0; b < boxes_.size(); ++b) {
      const BoxEntry& box = boxes_[b];
      for (int s : environment_shapes_) {
        const ShapeEntry& shape = shapes_[s];
        if (((box.touching_arms >> shape.arm) & 1u) != 0) continue;
        if (!world.arm_aabb[shape.arm].intersects(box.world_aabb)) continue;
        if (!ShapeMayTouchBox(shape, world.pose[s], world.half_axis[s], box)) continue;
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        if (fcl::collide(shape.geometry.get(), world.pose[s], box.geometry.get(), box.pose, request, result) > 0) {
          free = false;
          if (!on_collision(s, static_cast<int>(b), PairKind::kShapeBox)) return false;
        }
      }
    }
  }
  return free;
}

bool CellCollisionChecker::IsCollisionFree(const double* state) const {
  WorldShapes world;
  ComputeWorldShapes(state, &world);
  return RunCollisionPairs(world, [](int, int, PairKind) { return false; });
}

bool CellCollisionChecker::IsCollisionFree(const Eigen::Ref<const Eigen::VectorXd>& state) const {
  if (state.size() != total_dof_ || !state.allFinite()) return false;
  // Ref<const VectorXd> always views contiguous storage.
  return IsCollisionFree(state.data());
}

absl::Status CellCollisionChecker::ValidateState(const Eigen::Ref<const Eigen::VectorXd>& state) const {
  if (state.size() != total_dof_) {
    return absl::InvalidArgumentError(
        absl::StrCat("joint_positions: expected ", total_dof_, " values (all arms), got ", state.size()));
  }
  for (int i = 0; i < total_dof_; ++i) {
    if (!std::isfinite(state[i])) {
      return absl::InvalidArgumentError(absl::StrCat("joint_positions[", i, "]: not a finite number"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<CollisionReport> CellCollisionChecker::Check(const Eigen::Ref<const Eigen::VectorXd>& state,
                                                            bool find_all) const {
  if (absl::Status status = ValidateState(state); !status.ok()) return status;
  WorldShapes world;
  ComputeWorldShapes(state.data(), &world);
  CollisionReport report;
  RunCollisionPairs(world, [&](int a, int b, PairKind kind) {
    if (kind == PairKind::kEnvelope) {
      report.contacts.push_back(
          {absl::StrCat(arms_[a].name, "/", arms_[a].model->robot().tool_frame()), kSafetyEnvelopeBody});
    } else if (kind == PairKind::kCarryTilt) {
      report.contacts.push_back({shapes_[arms_[a].held_shape].name, kCarryTiltBody});
    } else {
      report.contacts.push_back(
          {shapes_[a].name, kind == PairKind::kShapeBox ? environment_[b].name : shapes_[b].name});
    }
    return find_all;
  });
  return report;
}

bool CellCollisionChecker::IsSegmentCollisionFree(const double* from, const double* to,
                                                  double max_step_rad) const {
  double largest = 0.0;
  for (int i = 0; i < total_dof_; ++i) largest = std::max(largest, std::abs(to[i] - from[i]));
  const int steps = std::max(1, static_cast<int>(std::ceil(largest / max_step_rad)));
  std::array<double, kMaxArms * kMaxBodies> state;
  for (int step = 0; step <= steps; ++step) {
    const double t = static_cast<double>(step) / steps;
    for (int i = 0; i < total_dof_; ++i) state[i] = from[i] + t * (to[i] - from[i]);
    if (!IsCollisionFree(state.data())) return false;
  }
  return true;
}

absl::StatusOr<CellCollisionChecker::PathCheck> CellCollisionChecker::CheckPath(
    const std::vector<Eigen::VectorXd>& waypoints, double max_step_rad) const {
  if (!(max_step_rad > 0.0) || !std::isfinite(max_step_rad)) {
    return absl::InvalidArgumentError("max_step_rad: must be a finite value > 0");
  }
  for (size_t w = 0; w < waypoints.size(); ++w) {
    if (absl::Status status = ValidateState(waypoints[w]); !status.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("waypoints[", w, "].", status.message()));
    }
  }
  PathCheck result;
  auto check_state = [&](const Eigen::VectorXd& state, int segment, double fraction) -> absl::Status {
    if (IsCollisionFree(state.data())) return absl::OkStatus();
    result.collision_free = false;
    result.segment = segment;
    result.fraction = fraction;
    absl::StatusOr<CollisionReport> report = Check(state);
    if (!report.ok()) return report.status();
    result.report = *std::move(report);
    return absl::OkStatus();
  };
  if (waypoints.size() == 1) {
    if (absl::Status status = check_state(waypoints[0], 0, 0.0); !status.ok()) return status;
    return result;
  }
  for (size_t w = 0; w + 1 < waypoints.size(); ++w) {
    const Eigen::VectorXd& from = waypoints[w];
    const Eigen::VectorXd& to = waypoints[w + 1];
    const double largest = (to - from).cwiseAbs().maxCoeff();
    const int steps = std::max(1, static_cast<int>(std::ceil(largest / max_step_rad)));
    for (int step = w == 0 ? 0 : 1; step <= steps; ++step) {
      const double t = static_cast<double>(step) / steps;
      if (absl::Status status = check_state(from + t * (to - from), static_cast<int>(w), t); !status.ok()) {
        return status;
      }
      if (!result.collision_free) return result;
    }
  }
  return result;
}

absl::StatusOr<double> CellCollisionChecker::MinimumDistance(const Eigen::Ref<const Eigen::VectorXd>& state) const {
  if (absl::Status status = ValidateState(state); !status.ok()) return status;
  WorldShapes world;
  ComputeWorldShapes(state.data(), &world);
  if (options_.tool_envelope.has_value()) {
    for (size_t a = 0; a < arms_.size(); ++a) {
      if (!options_.tool_envelope->contains(world.tool_tip[a])) return 0.0;
    }
  }
  for (size_t a = 0; a < arms_.size(); ++a) {
    if (arms_[a].min_carry_down_cos > -1.0 && !(world.tool_down_cos[a] >= arms_[a].min_carry_down_cos))
      return 0.0;
  }

  // Candidate pairs with a lower bound of their distance; exact distances are computed in increasing order
  // of the bound until the bound exceeds the best distance found.
  struct Candidate {
    double lower_bound;
    int a;
    int b;
    bool b_is_box;
    bool self;  // Within one arm: unpadded shapes.
  };
  std::vector<Candidate> candidates;
  auto sphere_bound = [&](int i, int j, bool self) {
    return (world.pose[i].translation() - world.pose[j].translation()).norm() -
           (self ? shapes_[i].unpadded.bounding_radius : shapes_[i].bounding_radius) -
           (self ? shapes_[j].unpadded.bounding_radius : shapes_[j].bounding_radius);
  };
  if (options_.check_self) {
    for (const auto& [i, j] : self_pairs_) candidates.push_back({sphere_bound(i, j, true), i, j, false, true});
  }
  if (options_.check_arm_arm) {
    for (const auto& [i, j] : arm_arm_pairs_) candidates.push_back({sphere_bound(i, j, false), i, j, false, false});
  }
  if (options_.check_environment) {
    for (size_t b = 0; b < boxes_.size(); ++b) {
      for (int s : environment_shapes_) {
        if (((boxes_[b].touching_arms >> shapes_[s].arm) & 1u) != 0) continue;
        const Eigen::Vector3d center = boxes_[b].inverse_pose * world.pose[s].translation();
        const double outside = (center.cwiseAbs() - boxes_[b].half_extents).cwiseMax(0.0).norm();
        candidates.push_back({outside - shapes_[s].bounding_radius, s, static_cast<int>(b), true, false});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& x, const Candidate& y) { return x.lower_bound < y.lower_bound; });
  double best = std::numeric_limits<double>::infinity();
  for (const Candidate& candidate : candidates) {
    if (candidate.lower_bound >= best) break;
    const ShapeEntry& a = shapes_[candidate.a];
    const double radius_a = candidate.self ? a.unpadded.radius : a.radius;
    const fcl::CollisionGeometry<double>* geometry_a = candidate.self ? a.unpadded.geometry.get() : a.geometry.get();
    double distance;
    if (!candidate.b_is_box && a.is_capsule && shapes_[candidate.b].is_capsule) {
      const ShapeEntry& b = shapes_[candidate.b];
      const double radius_b = candidate.self ? b.unpadded.radius : b.radius;
      const Eigen::Vector3d& ca = world.pose[candidate.a].translation();
      const Eigen::Vector3d& cb = world.pose[candidate.b].translation();
      const Eigen::Vector3d& ha = world.half_axis[candidate.a];
      const Eigen::Vector3d& hb = world.half_axis[candidate.b];
      distance = std::sqrt(SegmentSegmentSquaredDistance(ca - ha, ca + ha, cb - hb, cb + hb)) - radius_a - radius_b;
    } else {
      const fcl::CollisionGeometry<double>* other =
          candidate.b_is_box ? boxes_[candidate.b].geometry.get()
          : candidate.self   ? shapes_[candidate.b].unpadded.geometry.get()
                             : shapes_[candidate.b].geometry.get();
      const Eigen::Isometry3d& other_pose =
          candidate.b_is_box ? boxes_[candidate.b].pose : world.pose[candidate.b];
      distance = internal::GeometryDistance(*geometry_a, world.pose[candidate.a], *other, other_pose);
    }
    best = std::min(best, std::max(0.0, distance));
    if (best <= 0.0) return 0.0;
  }
  return best;
}

}  // namespace exs2d::robot
