#include "common/robot/robot_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <deque>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "urdf_model/model.h"
#include "urdf_parser/urdf_parser.h"

namespace exs2d::robot {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond rotation(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  out.linear() = rotation.normalized().toRotationMatrix();
  return out;
}

bool IsFinitePose(const Eigen::Isometry3d& pose) { return pose.matrix().allFinite(); }

// Motion of one joint at value q, in the joint frame.
absl::Status AppendCollisionShapes(const urdf::Link& link, int body, const Eigen::Isometry3d& link_in_body,
                                   std::vector<CollisionShape>* shapes) {
  for (size_t i = 0; i < link.collision_array.size(); ++i) {
    const urdf::CollisionSharedPtr& collision = link.collision_array[i];
    if (collision == nullptr || collision->geometry == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("link '", link.name, "': collision element ", i, " has no geometry"));
    }
    CollisionShape shape;
    shape.link_name = link.name;
    shape.element_name = collision->name;
    shape.body = body;
    shape.in_body = link_in_body * ToIsometry(collision->origin);
    const std::string where = absl::StrCat("link '", link.name, "' collision ", i,
                                           collision->name.empty() ? "" : " '", collision->name,
                                           collision->name.empty() ? "" : "'");
    switch (collision->geometry->type) {
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision->geometry);
        if (!(cylinder.radius > 0.0) || !(cylinder.length >= 0.0) || !std::isfinite(cylinder.radius) ||
            !std::isfinite(cylinder.length)) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": cylinder (capsule) needs radius > 0 and length >= 0"));
        }
        shape.type = ShapeType::kCapsule;
        shape.radius = cylinder.radius;
        shape.length = cylinder.length;
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(*collision->geometry);
        if (!(sphere.radius > 0.0) || !std::isfinite(sphere.radius)) {
          return absl::InvalidArgumentError(absl::StrCat(where, ": sphere needs radius > 0"));
        }
        shape.type = ShapeType::kCapsule;
        shape.radius = sphere.radius;
        shape.length = 0.0;
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(*collision->geometry);
        shape.type = ShapeType::kBox;
        shape.box_size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
        if (!(shape.box_size.array() > 0.0).all() || !shape.box_size.allFinite()) {
          return absl::InvalidArgumentError(absl::StrCat(where, ": box needs three sizes > 0"));
        }
        break;
      }
      case urdf::Geometry::MESH:
      default:
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": mesh collision geometry is not supported; use cylinders (capsules), "
                                "spheres or boxes"));
    }
    if (!IsFinitePose(shape.in_body)) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": origin is not finite"));
    }
    shapes->push_back(std::move(shape));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<RobotModel>> RobotModel::CreateFromUrdfString(
    absl::string_view urdf_xml, const RobotModelOptions& options) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(std::string(urdf_xml));
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("urdf: parse error: ", e.what()));
  }
  if (model == nullptr) {
    return absl::InvalidArgumentError("urdf: the XML is not a valid URDF (urdfdom parseURDF failed)");
  }
  return Build(*model, options);
}

absl::StatusOr<std::unique_ptr<RobotModel>> RobotModel::CreateFromUrdfFile(const std::string& path,
                                                                         const RobotModelOptions& options) {
  std::ifstream file(path);
  if (!file) {
    return absl::NotFoundError(absl::StrCat("urdf: cannot read file '", path, "'"));
  }
  std::stringstream buffer;
  buffer << file.rdbuf();
  absl::StatusOr<std::unique_ptr<RobotModel>> model = CreateFromUrdfString(buffer.str(), options);
  if (!model.ok()) {
    return absl::Status(model.status().code(), absl::StrCat(path, ": ", model.status().message()));
  }
  return model;
}

absl::StatusOr<std::unique_ptr<RobotModel>> RobotModel::Build(const urdf::ModelInterface& urdf_model,
                                                             const RobotModelOptions& options) {
  urdf::LinkConstSharedPtr base = urdf_model.getLink(options.base_link);
  if (base == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("urdf: base_link '", options.base_link, "' is not a link of robot '",
                     urdf_model.getName(), "'"));
  }
  urdf::LinkConstSharedPtr tool = urdf_model.getLink(options.tool_frame);
  if (tool == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("urdf: tool_frame '", options.tool_frame, "' is not a link of robot '",
                     urdf_model.getName(), "'"));
  }

  // Path of links from the tool up to the base.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr link = tool; link != nullptr; link = link->getParent()) {
    path.push_back(link);
    if (link == base) break;
  }
  if (path.back() != base) {
    return absl::InvalidArgumentError(absl::StrCat("urdf: tool_frame '", options.tool_frame,
                                                   "' is not below base_link '", options.base_link, "'"));
  }
  std::reverse(path.begin(), path.end());

  auto robot = std::unique_ptr<RobotModel>(new RobotModel());
  robot->robot_name_ = urdf_model.getName();
  robot->base_link_ = options.base_link;
  robot->tool_frame_ = options.tool_frame;

  // Chain links with their body and pose in the body frame.
  struct ChainLink {
    urdf::LinkConstSharedPtr link;
    int body;
    Eigen::Isometry3d in_body;
  };
  std::vector<ChainLink> chain_links;
  chain_links.push_back({base, 0, Eigen::Isometry3d::Identity()});
  for (size_t i = 1; i < path.size(); ++i) {
    const urdf::Link& child = *path[i];
    const urdf::JointSharedPtr& joint = child.parent_joint;
    const ChainLink& parent = chain_links.back();
    const Eigen::Isometry3d origin = parent.in_body * ToIsometry(joint->parent_to_joint_origin_transform);
    if (!IsFinitePose(origin)) {
      return absl::InvalidArgumentError(absl::StrCat("urdf: joint '", joint->name, "': origin is not finite"));
    }
    if (joint->type == urdf::Joint::FIXED) {
      chain_links.push_back({path[i], parent.body, origin});
      continue;
    }
    JointInfo info;
    info.name = joint->name;
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
        info.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        info.type = JointType::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        info.type = JointType::kPrismatic;
        break;
      default:
        return absl::InvalidArgumentError(absl::StrCat(
            "urdf: joint '", joint->name, "': only revolute, continuous, prismatic and fixed joints are supported"));
    }
    Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) {
      return absl::InvalidArgumentError(absl::StrCat("urdf: joint '", joint->name, "': axis is zero"));
    }
    axis.normalize();
    if (joint->limits == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("urdf: joint '", joint->name, "': missing <limit>"));
    }
    if (info.type == JointType::kContinuous) {
      info.lower = -kPi;
      info.upper = kPi;
    } else {
      info.lower = joint->limits->lower;
      info.upper = joint->limits->upper;
      if (!std::isfinite(info.lower) || !std::isfinite(info.upper) || !(info.lower < info.upper)) {
        return absl::InvalidArgumentError(absl::StrCat("urdf: joint '", joint->name,
                                                       "': limit needs finite lower < upper, got lower=",
                                                       info.lower, " upper=", info.upper));
      }
    }
    info.max_velocity = joint->limits->velocity;
    if (!(info.max_velocity > 0.0) || !std::isfinite(info.max_velocity)) {
      return absl::InvalidArgumentError(absl::StrCat("urdf: joint '", joint->name,
                                                     "': limit velocity must be > 0, got ",
                                                     info.max_velocity));
    }
    robot->joints_.push_back(info);
    int axis_sign_z = 0;
    if ((axis - Eigen::Vector3d::UnitZ()).norm() < 1e-12) axis_sign_z = 1;
    if ((axis + Eigen::Vector3d::UnitZ()).norm() < 1e-12) axis_sign_z = -1;
    robot->chain_.push_back({origin, axis, info.type, axis_sign_z});
    chain_links.push_back({path[i], static_cast<int>(robot->joints_.size()), Eigen::Isometry3d::Identity()});
  }
  robot->tool_in_last_body_ = chain_links.back().in_body;
  robot->PrepareReachScreen();

  // Chain links first (base to tool), then links hanging off them through fixed joints only.
  std::deque<ChainLink> pending(chain_links.begin(), chain_links.end());
  std::vector<std::string> chain_names;
  for (const ChainLink& link : chain_links) chain_names.push_back(link.link->name);
  auto in_chain = [&chain_names](const std::string& name) {
    return std::find(chain_names.begin(), chain_names.end(), name) != chain_names.end();
  };
  while (!pending.empty()) {
    ChainLink current = pending.front();
    pending.pop_front();
    robot->links_.push_back({current.link->name, current.body, current.in_body});
    RETURN_IF_ERROR(AppendCollisionShapes(*current.link, current.body, current.in_body, &robot->shapes_));
    for (const urdf::JointSharedPtr& joint : current.link->child_joints) {
      if (joint->type != urdf::Joint::FIXED || in_chain(joint->child_link_name)) continue;
      urdf::LinkConstSharedPtr child = urdf_model.getLink(joint->child_link_name);
      if (child == nullptr) continue;
      pending.push_back(
          {child, current.body, current.in_body * ToIsometry(joint->parent_to_joint_origin_transform)});
    }
  }
  return robot;
}

Eigen::VectorXd RobotModel::lower_limits() const {
  Eigen::VectorXd out(dof());
  for (int i = 0; i < dof(); ++i) out[i] = joints_[i].lower;
  return out;
}

Eigen::VectorXd RobotModel::upper_limits() const {
  Eigen::VectorXd out(dof());
  for (int i = 0; i < dof(); ++i) out[i] = joints_[i].upper;
  return out;
}

Eigen::VectorXd RobotModel::max_velocities() const {
  Eigen::VectorXd out(dof());
  for (int i = 0; i < dof(); ++i) out[i] = joints_[i].max_velocity;
  return out;
}

absl::Status RobotModel::ValidateJointPositions(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                double tolerance) const {
  if (q.size() != dof()) {
    return absl::InvalidArgumentError(
        absl::StrCat("joint_positions: expected ", dof(), " values for robot '", robot_name_, "', got ",
                     q.size()));
  }
  for (int i = 0; i < dof(); ++i) {
    if (!std::isfinite(q[i])) {
      return absl::InvalidArgumentError(absl::StrCat("joint_positions[", i, "] (", joints_[i].name,
                                                     "): not a finite number"));
    }
    if (q[i] < joints_[i].lower - tolerance || q[i] > joints_[i].upper + tolerance) {
      return absl::InvalidArgumentError(absl::StrCat("joint_positions[", i, "] (", joints_[i].name, "): ", q[i],
                                                     " is outside the limits [", joints_[i].lower, ", ",
                                                     joints_[i].upper, "]"));
    }
  }
  return absl::OkStatus();
}

bool RobotModel::WithinLimits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance) const {
  return ValidateJointPositions(q, tolerance).ok();
}

void RobotModel::ApplyJoint(const ChainJoint& joint, double q, Eigen::Isometry3d* pose) {
  *pose = *pose * joint.origin;
  if (joint.type == JointType::kPrismatic) {
    pose->translation() += pose->linear() * (joint.axis * q);
  } else if (joint.axis_sign_z != 0) {
    // Rotation about the joint frame's z: only the first two columns change.
    const double angle = joint.axis_sign_z * q;
    const double c = std::cos(angle);
    const double s = std::sin(angle);
    auto linear = pose->linear();
    const Eigen::Vector3d x = linear.col(0);
    const Eigen::Vector3d y = linear.col(1);
    linear.col(0) = c * x + s * y;
    linear.col(1) = c * y - s * x;
  } else {
    pose->linear() = pose->linear() * Eigen::AngleAxisd(q, joint.axis).toRotationMatrix();
  }
}

void RobotModel::ComputeBodyPoses(const double* q, Eigen::Isometry3d* body_poses) const {
  body_poses[0].setIdentity();
  for (int i = 0; i < dof(); ++i) {
    body_poses[i + 1] = body_poses[i];
    ApplyJoint(chain_[i], q[i], &body_poses[i + 1]);
  }
}

Eigen::Isometry3d RobotModel::ToolPose(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  assert(q.size() == dof());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < dof(); ++i) ApplyJoint(chain_[i], q[i], &pose);
  return pose * tool_in_last_body_;
}

std::vector<Eigen::Isometry3d> RobotModel::ComputeLinkPoses(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  assert(q.size() == dof());
  std::vector<Eigen::Isometry3d> bodies(num_bodies());
  ComputeBodyPoses(q.data(), bodies.data());
  std::vector<Eigen::Isometry3d> out;
  out.reserve(links_.size());
  for (const LinkInfo& link : links_) out.push_back(bodies[link.body] * link.in_body);
  return out;
}

absl::StatusOr<Eigen::Isometry3d> RobotModel::LinkPose(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                       absl::string_view link_name) const {
  RETURN_IF_ERROR(ValidateJointPositions(q, std::numeric_limits<double>::infinity()));
  for (const LinkInfo& link : links_) {
    if (link.name != link_name) continue;
    std::vector<Eigen::Isometry3d> bodies(num_bodies());
    ComputeBodyPoses(q.data(), bodies.data());
    return bodies[link.body] * link.in_body;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("link_name: '", link_name, "' is not a link of the model of robot '", robot_name_, "'"));
}

Eigen::MatrixXd RobotModel::Jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  assert(q.size() == dof());
  Eigen::MatrixXd jacobian(6, dof());
  Eigen::Isometry3d pose;
  ToolPoseAndJacobian(q.data(), &pose, jacobian);
  return jacobian;
}

void RobotModel::ToolPoseAndJacobian(const double* q, Eigen::Isometry3d* pose,
                                     Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  assert(jacobian.rows() == 6 && jacobian.cols() == dof());
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  // Joint axes and origins in the base frame go into the Jacobian's columns first; the linear part is
  // completed once the tool position is known.
  for (int i = 0; i < dof(); ++i) {
    const ChainJoint& joint = chain_[i];
    const Eigen::Isometry3d joint_frame = frame * joint.origin;
    jacobian.block<3, 1>(3, i) = joint_frame.linear() * joint.axis;
    jacobian.block<3, 1>(0, i) = joint_frame.translation();
    ApplyJoint(joint, q[i], &frame);
  }
  *pose = frame * tool_in_last_body_;
  const Eigen::Vector3d tool_position = pose->translation();
  for (int i = 0; i < dof(); ++i) {
    const Eigen::Vector3d axis = jacobian.block<3, 1>(3, i);
    if (chain_[i].type == JointType::kPrismatic) {
      jacobian.block<3, 1>(0, i) = axis;
      jacobian.block<3, 1>(3, i).setZero();
    } else {
      const Eigen::Vector3d origin = jacobian.block<3, 1>(0, i);
      jacobian.block<3, 1>(0, i) = axis.cross(tool_position - origin);
    }
  }
}

void RobotModel::PrepareReachScreen() {
  const int n = dof();
  reach_screen_ = n >= 3 && std::none_of(chain_.begin(), chain_.end(), [](const ChainJoint& joint) {
                    return joint.type == JointType::kPrismatic;
                  });
  if (!reach_screen_) return;
  // body_1 = origin_0 * R(q0): its origin does not move.
  reach_shoulder_ = chain_[0].origin.translation();
  // body_n = body_{n-1} * origin_{n-1} * R(a, q): body_{n-1}.t = body_n.t - body_n.R * R(a, -q) * w with
  // w = origin.R^T * origin.t, whose part along a is fixed and whose rest sweeps a circle.
  const ChainJoint& last = chain_[n - 1];
  const Eigen::Vector3d w = last.origin.linear().transpose() * last.origin.translation();
  reach_axial_offset_ = last.axis * last.axis.dot(w);
  reach_radial_offset_m_ = (w - reach_axial_offset_).norm();
  reach_last_body_in_tool_ = tool_in_last_body_.inverse();
  // body_{n-1}.t - body_1.t = sum over t = 1..n-2 of v_t = body_t.R * origin_t.t, and body_t.R maps joint
  // t-1's axis to that joint's world axis. So v_t's component along that axis is fixed (origin_t.t . axis)
  // and the rest has a fixed length. Over a run of joints with one common world axis (a planar subchain:
  // origin.R * axis = previous axis), the along-axis parts add up exactly and the rest at most linearly:
  // |sum| <= hypot(sum along, sum across). Runs add up by the triangle inequality. For the Pro 630 (joints
  // 2-4 parallel): hypot(0.088, 0.269 + 0.266 + 0.095) = 0.636 m (a plain sum of offsets gives 0.644 m).
  reach_m_ = 0.0;
  double along_sum = 0.0;
  double across_sum = 0.0;
  for (int t = 1; t + 1 < n; ++t) {
    const bool same_axis =
        t >= 2 && (chain_[t - 1].origin.linear() * chain_[t - 1].axis - chain_[t - 2].axis).norm() < 1e-9;
    if (!same_axis) {
      reach_m_ += std::hypot(along_sum, across_sum);
      along_sum = 0.0;
      across_sum = 0.0;
    }
    const Eigen::Vector3d& axis = chain_[t - 1].axis;
    const Eigen::Vector3d offset = chain_[t].origin.translation();
    const double along = offset.dot(axis);
    along_sum += along;
    across_sum += (offset - along * axis).norm();
  }
  reach_m_ += std::hypot(along_sum, across_sum);
}

bool RobotModel::MayReach(const Eigen::Isometry3d& tool_in_base, double tolerance_m) const {
  if (!reach_screen_) return true;
  const Eigen::Isometry3d last_body = tool_in_base * reach_last_body_in_tool_;
  const Eigen::Vector3d centre = last_body.translation() - last_body.linear() * reach_axial_offset_;
  // The tool may sit up to tolerance_m away from the target: the whole chain shifts by at most that.
  return (centre - reach_shoulder_).norm() - reach_radial_offset_m_ <= reach_m_ + tolerance_m;
}

}  // namespace exs2d::robot
