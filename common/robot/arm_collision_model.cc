#include "common/robot/arm_collision_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/robot/shape_distance.h"
#include "fcl/geometry/shape/box.h"
#include "fcl/geometry/shape/capsule.h"

namespace exs2d::robot {
namespace {

// Unpadded distance (self-collision geometry).
double ShapeDistance(const ArmCollisionModel::Shape& a, const Eigen::Isometry3d& pose_a,
                     const ArmCollisionModel::Shape& b, const Eigen::Isometry3d& pose_b) {
  if (a.type == ShapeType::kCapsule && b.type == ShapeType::kCapsule) {
    const Eigen::Vector3d axis_a = pose_a.linear().col(2) * a.half_length;
    const Eigen::Vector3d axis_b = pose_b.linear().col(2) * b.half_length;
    return std::sqrt(internal::SegmentSegmentSquaredDistance(
               pose_a.translation() - axis_a, pose_a.translation() + axis_a, pose_b.translation() - axis_b,
               pose_b.translation() + axis_b)) -
           a.self_radius - b.self_radius;
  }
  return internal::GeometryDistance(*a.self_geometry, pose_a, *b.self_geometry, pose_b);
}

}  // namespace

absl::StatusOr<std::unique_ptr<ArmCollisionModel>> ArmCollisionModel::Create(
    std::shared_ptr<const RobotModel> robot, const ArmCollisionOptions& options) {
  if (robot == nullptr) return absl::InvalidArgumentError("robot: must not be null");
  if (!(options.padding_m >= 0.0) || !std::isfinite(options.padding_m)) {
    return absl::InvalidArgumentError("collision.padding_m: must be a finite value >= 0");
  }
  if (robot->collision_shapes().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot '", robot->robot_name(), "': no collision geometry on the chain links"));
  }
  auto has_link = [&robot](const std::string& name) {
    for (const LinkInfo& link : robot->links()) {
      if (link.name == name) return true;
    }
    return false;
  };
  for (const auto& [a, b] : options.disabled_link_pairs) {
    for (const std::string& name : {a, b}) {
      if (!has_link(name)) {
        return absl::InvalidArgumentError(
            absl::StrCat("collision.disabled_link_pairs: '", name, "' is not a link of the model"));
      }
    }
  }

  std::vector<CollisionShape> sources = robot->collision_shapes();
  for (size_t k = 0; k < options.tool_boxes.size(); ++k) {
    const ArmCollisionOptions::ToolBox& box = options.tool_boxes[k];
    if (box.name.empty() || !box.size_m.allFinite() || !(box.size_m.array() > 0.0).all() ||
        !box.in_tool.matrix().allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("collision.tool_boxes[", k, "]: needs a name, a finite pose and sizes > 0"));
    }
    CollisionShape shape;
    shape.link_name = box.name;
    shape.body = robot->tool_body();
    shape.type = ShapeType::kBox;
    shape.in_body = robot->tool_in_last_body() * box.in_tool;
    shape.box_size = box.size_m;
    sources.push_back(std::move(shape));
  }

  auto model = std::unique_ptr<ArmCollisionModel>(new ArmCollisionModel());
  model->robot_ = robot;
  model->padding_m_ = options.padding_m;
  for (const CollisionShape& source : sources) {
    Shape shape;
    shape.body = source.body;
    shape.link_name = source.link_name;
    shape.type = source.type;
    shape.in_body = source.in_body;
    if (source.type == ShapeType::kCapsule) {
      shape.radius = source.radius + options.padding_m;
      shape.half_length = source.length / 2.0;
      shape.bounding_radius = shape.half_length + shape.radius;
      shape.geometry = std::make_shared<fcl::Capsuled>(shape.radius, source.length);
      shape.self_radius = source.radius;
      shape.self_bounding_radius = shape.half_length + shape.self_radius;
      shape.self_geometry = options.padding_m > 0.0 ? std::make_shared<fcl::Capsuled>(source.radius, source.length)
                                                    : shape.geometry;
    } else {
      shape.half_extents = source.box_size / 2.0 + Eigen::Vector3d::Constant(options.padding_m);
      shape.bounding_radius = shape.half_extents.norm();
      const Eigen::Vector3d size = 2.0 * shape.half_extents;
      shape.geometry = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
      shape.self_half_extents = source.box_size / 2.0;
      shape.self_bounding_radius = shape.self_half_extents.norm();
      shape.self_geometry =
          options.padding_m > 0.0
              ? std::make_shared<fcl::Boxd>(source.box_size.x(), source.box_size.y(), source.box_size.z())
              : shape.geometry;
    }
    model->shapes_.push_back(std::move(shape));
  }

  auto disabled = [&options](const std::string& a, const std::string& b) {
    for (const auto& [x, y] : options.disabled_link_pairs) {
      if ((x == a && y == b) || (x == b && y == a)) return true;
    }
    return false;
  };
  const int count = static_cast<int>(model->shapes_.size());
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      const Shape& a = model->shapes_[i];
      const Shape& b = model->shapes_[j];
      // A serial chain: bodies k and k+1 share a joint, so their shapes touch by design.
      if (std::abs(a.body - b.body) <= 1) continue;
      if (disabled(a.link_name, b.link_name)) continue;
      candidates.emplace_back(i, j);
    }
  }

  // Pairs whose distance is the same in every pose (e.g. a wrist capsule and a tool that only spin about
  // each other's axes) can never collide if they are apart once; testing them would only cost time and pin
  // MinimumDistance to a constant. Detected by sampling with a fixed seed.
  constexpr int kSamples = 256;
  constexpr double kRigidTolerance = 1e-6;
  std::vector<double> min_distance(candidates.size(), std::numeric_limits<double>::infinity());
  std::vector<double> max_distance(candidates.size(), -std::numeric_limits<double>::infinity());
  std::mt19937 generator(0);
  std::vector<Eigen::Isometry3d> bodies(robot->num_bodies());
  Eigen::VectorXd q(robot->dof());
  for (int sample = 0; sample < kSamples; ++sample) {
    for (int k = 0; k < robot->dof(); ++k) {
      q[k] = std::uniform_real_distribution<double>(robot->joints()[k].lower, robot->joints()[k].upper)(generator);
    }
    robot->ComputeBodyPoses(q.data(), bodies.data());
    for (size_t p = 0; p < candidates.size(); ++p) {
      const Shape& a = model->shapes_[candidates[p].first];
      const Shape& b = model->shapes_[candidates[p].second];
      const double distance = ShapeDistance(a, bodies[a.body] * a.in_body, b, bodies[b.body] * b.in_body);
      min_distance[p] = std::min(min_distance[p], distance);
      max_distance[p] = std::max(max_distance[p], distance);
    }
  }
  for (size_t p = 0; p < candidates.size(); ++p) {
    const bool rigid = max_distance[p] - min_distance[p] < kRigidTolerance && min_distance[p] > 0.0;
    if (!rigid) model->self_pairs_.push_back(candidates[p]);
  }
  return model;
}

}  // namespace exs2d::robot
