#include "services/arm_gateway/backends/sim/mjcf_builder.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "common/status/status_macros.h"

namespace exs2d::arm_gateway::sim {
namespace {

// Collision bits. Movable objects touch everything; static bodies (table, obstacles, fixtures) touch
// objects and the suction cup; arm links touch movable objects only. Arm-arm and arm-environment contacts
// are the planner's and the safety layer's job (docs/architecture.md §6, §9), not the simulator's.
constexpr int kBitMovable = 1;
constexpr int kBitStatic = 2;
constexpr int kBitArm = 4;

// Suction cup: a flat pad just above the tip, so pressing an object with the tip is a real contact.
constexpr double kCupHalfSizeM = 0.01;
constexpr double kCupHalfHeightM = 0.005;
constexpr double kCupMassKg = 0.01;

std::string Num(double v) { return absl::StrFormat("%.10g", v); }
std::string Vec(const Eigen::Vector3d& v) { return absl::StrCat(Num(v.x()), " ", Num(v.y()), " ", Num(v.z())); }
std::string Quat(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  return absl::StrCat(Num(n.w()), " ", Num(n.x()), " ", Num(n.y()), " ", Num(n.z()));
}
std::string PoseAttrs(const Pose& p) {
  return absl::StrCat("pos=\"", Vec(p.position_m), "\" quat=\"", Quat(p.orientation), "\"");
}
std::string Rgba(const std::array<double, 4>& c) {
  return absl::StrCat(Num(c[0]), " ", Num(c[1]), " ", Num(c[2]), " ", Num(c[3]));
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

absl::Status CheckPose(const Pose& p, absl::string_view field) {
  if (!Finite(p.position_m)) return absl::InvalidArgumentError(absl::StrCat(field, ".position_m: not finite"));
  const double n = p.orientation.coeffs().norm();
  if (!std::isfinite(n) || n < 1e-6) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".orientation: not a valid quaternion"));
  }
  return absl::OkStatus();
}

absl::Status CheckBox(const SimBox& box, absl::string_view field) {
  absl::Status st = CheckPose(box.pose, absl::StrCat(field, ".pose"));
  if (!st.ok()) return st;
  if (!Finite(box.size_m) || box.size_m.minCoeff() <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".size_m: every extent must be finite and > 0"));
  }
  return absl::OkStatus();
}

absl::Status CheckPositive(double v, absl::string_view field) {
  if (!std::isfinite(v) || v <= 0.0) return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite and > 0"));
  return absl::OkStatus();
}

void AppendMaterial(std::string* xml, absl::string_view name, const std::array<double, 4>& rgba) {
  // No specular highlight and no reflection: an upward face lit by the top-down headlight renders at its
  // exact colour, which colour-based grounding relies on.
  absl::StrAppend(xml, "    <material name=\"", name, "\" rgba=\"", Rgba(rgba),
                  "\" specular=\"0\" shininess=\"0\" reflectance=\"0\"/>\n");
}

// Two finger bodies in the tool body: each slides along tool x (joint value = its pad's distance from the
// centre line, 0 = closed, stroke / 2 = open), its pad a box from the tool frame (the tips) back along -z.
// The pads touch movable objects and static bodies (fixtures, the table), like the cup; torsional friction
// (condim 4) keeps a held object from pivoting about the line between the pads.
void AppendFingers(std::string* xml, const SimParallelGripperSpec& gripper, const SimPhysicsOptions& ph,
                   int arm, const std::string& pad) {
  const double t = gripper.finger_thickness_m;
  for (int f = 0; f < 2; ++f) {
    const double side = f == 0 ? -1.0 : 1.0;
    absl::StrAppend(xml, pad, "  <body name=\"a", arm, "_finger", f, "\" pos=\"0 0 0\">\n");
    absl::StrAppend(xml, pad, "    <joint name=\"", MjcfNames::FingerJoint(arm, f),
                    "\" type=\"slide\" axis=\"", Num(side), " 0 0\" limited=\"true\" range=\"0 ",
                    Num(0.5 * gripper.stroke_m), "\" armature=\"", Num(ph.gripper_armature_kg),
                    "\" damping=\"", Num(ph.gripper_damping), "\"/>\n");
    absl::StrAppend(xml, pad, "    <geom name=\"", MjcfNames::FingerGeom(arm, f), "\" type=\"box\" pos=\"",
                    Num(side * 0.5 * t), " 0 ", Num(-0.5 * gripper.finger_length_m), "\" size=\"",
                    Num(0.5 * t), " ", Num(0.5 * gripper.finger_width_m), " ",
                    Num(0.5 * gripper.finger_length_m), "\" mass=\"", Num(ph.gripper_finger_mass_kg),
                    "\" material=\"cup\" contype=\"", kBitArm, "\" conaffinity=\"", kBitStatic,
                    "\" condim=\"4\" friction=\"", Num(ph.gripper_friction), " ",
                    Num(ph.gripper_torsional_friction), " 0.0001\" group=\"1\"/>\n");
    absl::StrAppend(xml, pad, "  </body>\n");
  }
}

void AppendArmBody(std::string* xml, const UrdfChain& chain, const SimParallelGripperSpec* gripper,
                   const SimPhysicsOptions& physics, int arm, size_t link_index, int* joint_counter,
                   int indent) {
  const UrdfChainLink& link = chain.links[link_index];
  const std::string pad(indent, ' ');
  const bool is_tool = link_index + 1 == chain.links.size();
  if (is_tool) {
    absl::StrAppend(xml, pad, "<body name=\"", MjcfNames::ToolBody(arm), "\" ", PoseAttrs(link.origin), ">\n");
  } else {
    absl::StrAppend(xml, pad, "<body name=\"a", arm, "_l", link_index, "\" ", PoseAttrs(link.origin), ">\n");
  }
  if (link.revolute) {
    const int j = (*joint_counter)++;
    absl::StrAppend(xml, pad, "  <joint name=\"", MjcfNames::Joint(arm, j), "\" type=\"hinge\" axis=\"",
                    Vec(link.axis), "\"");
    if (link.limited) {
      absl::StrAppend(xml, " limited=\"true\" range=\"", Num(link.lower_rad), " ", Num(link.upper_rad), "\"");
    } else {
      absl::StrAppend(xml, " limited=\"false\"");
    }
    absl::StrAppend(xml, "/>\n");
  }
  if (link.inertial.present && link.inertial.mass_kg > 0.0) {
    // MJCF's fullinertia excludes a frame rotation: express the tensor in the link frame instead.
    const Eigen::Matrix3d r = link.inertial.frame.orientation.normalized().toRotationMatrix();
    const Eigen::Matrix3d I = r * link.inertial.inertia_kg_m2 * r.transpose();
    absl::StrAppend(xml, pad, "  <inertial pos=\"", Vec(link.inertial.frame.position_m), "\" mass=\"",
                    Num(link.inertial.mass_kg), "\" fullinertia=\"", Num(I(0, 0)), " ", Num(I(1, 1)), " ",
                    Num(I(2, 2)), " ", Num(I(0, 1)), " ", Num(I(0, 2)), " ", Num(I(1, 2)), "\"/>\n");
  }
  // Links after the last revolute joint carry the tool: they may touch the table and fixtures as well.
  int last_revolute = 0;
  for (size_t i = 0; i < chain.links.size(); ++i) {
    if (chain.links[i].revolute) last_revolute = static_cast<int>(i);
  }
  const int conaffinity = static_cast<int>(link_index) >= last_revolute ? kBitStatic : 0;
  int geom_index = 0;
  for (const UrdfCollision& c : link.collisions) {
    absl::StrAppend(xml, pad, "  <geom name=\"a", arm, "_l", link_index, "_g", geom_index++, "\" ",
                    PoseAttrs(c.pose), " material=\"arm\" contype=\"", kBitArm, "\" conaffinity=\"",
                    conaffinity, "\" group=\"1\"");
    switch (c.shape) {
      case UrdfCollision::Shape::kCapsule:
        absl::StrAppend(xml, " type=\"capsule\" size=\"", Num(c.radius_m), " ", Num(0.5 * c.length_m), "\"");
        break;
      case UrdfCollision::Shape::kBox:
        absl::StrAppend(xml, " type=\"box\" size=\"", Vec(0.5 * c.size_m), "\"");
        break;
      case UrdfCollision::Shape::kSphere:
        absl::StrAppend(xml, " type=\"sphere\" size=\"", Num(c.radius_m), "\"");
        break;
    }
    // Mass comes from the URDF inertials; geoms only shape contacts.
    absl::StrAppend(xml, " mass=\"0\"/>\n");
  }
  if (is_tool && gripper != nullptr) {
    absl::StrAppend(xml, pad, "  <site name=\"", MjcfNames::TipSite(arm),
                    "\" pos=\"0 0 0\" size=\"0.003\" group=\"5\"/>\n");
    AppendFingers(xml, *gripper, physics, arm, pad);
  } else if (is_tool) {
    absl::StrAppend(xml, pad, "  <site name=\"", MjcfNames::TipSite(arm), "\" pos=\"0 0 0\" size=\"0.003\" group=\"5\"/>\n");
    absl::StrAppend(xml, pad, "  <geom name=\"", MjcfNames::CupGeom(arm), "\" type=\"box\" pos=\"0 0 ",
                    Num(-kCupHalfHeightM), "\" size=\"", Num(kCupHalfSizeM), " ", Num(kCupHalfSizeM), " ",
                    Num(kCupHalfHeightM), "\" mass=\"", Num(kCupMassKg), "\" material=\"cup\" contype=\"",
                    kBitArm, "\" conaffinity=\"", kBitStatic, "\" group=\"1\"/>\n");
  } else {
    AppendArmBody(xml, chain, gripper, physics, arm, link_index + 1, joint_counter, indent + 2);
  }
  absl::StrAppend(xml, pad, "</body>\n");
}

}  // namespace

std::string MjcfNames::Joint(int arm, int joint) { return absl::StrCat("a", arm, "_j", joint); }
std::string MjcfNames::PositionActuator(int arm, int joint) { return absl::StrCat("a", arm, "_p", joint); }
std::string MjcfNames::VelocityActuator(int arm, int joint) { return absl::StrCat("a", arm, "_v", joint); }
std::string MjcfNames::ToolBody(int arm) { return absl::StrCat("a", arm, "_tool"); }
std::string MjcfNames::TipSite(int arm) { return absl::StrCat("a", arm, "_tip"); }
std::string MjcfNames::CupGeom(int arm) { return absl::StrCat("a", arm, "_cup"); }
std::string MjcfNames::ObjectBody(int object) { return absl::StrCat("o", object); }
std::string MjcfNames::SuctionWeld(int arm, int object) { return absl::StrCat("w", arm, "_", object); }
std::string MjcfNames::ClothNodeBody(int object, int i, int j) {
  return absl::StrCat("o", object, "cB", i, "_", j);
}
std::string MjcfNames::ClothNodeWeld(int arm, int object, int node) {
  return absl::StrCat("w", arm, "_", object, "_n", node);
}

absl::StatusOr<std::string> ClothBodyMjcf(const SimObjectSpec& object, int index) {
  const SimClothSpec& cloth = object.cloth;
  const std::string field = absl::StrCat("objects[", index, "].cloth");
  if (cloth.count < 3 || cloth.count > 15 || cloth.count % 2 == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".count: must be odd, 3..15 (got ", cloth.count, ")"));
  }
  RETURN_IF_ERROR(CheckPositive(cloth.spacing_m, absl::StrCat(field, ".spacing_m")));
  RETURN_IF_ERROR(CheckPositive(cloth.node_radius_m, absl::StrCat(field, ".node_radius_m")));
  if (cloth.node_radius_m >= 0.5 * cloth.spacing_m) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".node_radius_m: must be < spacing_m / 2"));
  }
  if (!std::isfinite(cloth.joint_damping) || cloth.joint_damping < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".joint_damping: must be finite and >= 0"));
  }
  RETURN_IF_ERROR(CheckPositive(object.mass_kg, absl::StrCat("objects[", index, "].mass_kg")));
  const int c = cloth.count / 2;
  const double node_mass = object.mass_kg / (cloth.count * cloth.count);
  std::string xml;
  // The composite's parent body is its centre element (MuJoCo names it <prefix>B<c>_<c>). The skin is what
  // the camera sees; it is inflated to the nodes' radius, so its top face lies where the spheres' tops do.
  // The object frame is the cloth's bottom: the centre node lies one node radius above it.
  Pose centre = object.pose;
  centre.position_m += centre.orientation.normalized() * Eigen::Vector3d(0.0, 0.0, cloth.node_radius_m);
  absl::StrAppend(&xml, "    <body name=\"", MjcfNames::ClothNodeBody(index, c, c), "\" ", PoseAttrs(centre),
                  ">\n      <freejoint/>\n      <composite prefix=\"o", index, "c\" type=\"cloth\" count=\"",
                  cloth.count, " ", cloth.count, " 1\" spacing=\"", Num(cloth.spacing_m),
                  "\" flatinertia=\"0.01\">\n        <joint kind=\"main\" damping=\"",
                  Num(cloth.joint_damping), "\"/>\n        <skin material=\"m", index, "\" rgba=\"",
                  Rgba(object.rgba), "\" inflate=\"", Num(cloth.node_radius_m),
                  "\" subgrid=\"2\"/>\n        <geom type=\"sphere\" size=\"", Num(cloth.node_radius_m),
                  "\" mass=\"", Num(node_mass), "\" contype=\"", kBitMovable, "\" conaffinity=\"",
                  kBitMovable | kBitStatic | kBitArm, "\" friction=\"", Num(object.friction),
                  " 0.005 0.0001\" group=\"3\"/>\n      </composite>\n    </body>\n");
  return xml;
}
std::string MjcfNames::FingerJoint(int arm, int finger) { return absl::StrCat("a", arm, "_fj", finger); }
std::string MjcfNames::FingerActuator(int arm, int finger) { return absl::StrCat("a", arm, "_fa", finger); }
std::string MjcfNames::FingerGeom(int arm, int finger) { return absl::StrCat("a", arm, "_fg", finger); }

absl::Status ValidateWorldConfig(const SimWorldConfig& config, const std::vector<UrdfChain>& chains) {
  if (config.arms.empty()) return absl::InvalidArgumentError("arms: at least one arm is required");
  if (chains.size() != config.arms.size()) return absl::InternalError("one URDF chain per arm expected");
  std::set<std::string> names;
  for (size_t i = 0; i < config.arms.size(); ++i) {
    const SimArmSpec& arm = config.arms[i];
    const std::string field = absl::StrCat("arms[", i, "]");
    if (arm.name.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".name: empty"));
    if (!names.insert(arm.name).second) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".name: duplicate arm name '", arm.name, "'"));
    }
    RETURN_IF_ERROR(CheckPose(arm.base_pose, absl::StrCat(field, ".base_pose")));
    const UrdfChain& chain = chains[i];
    if (chain.dof() == 0) return absl::InvalidArgumentError(absl::StrCat(field, ".urdf_xml: no revolute joint"));
    if (static_cast<int>(arm.park_joints_rad.size()) != chain.dof()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".park_joints_rad: expected ", chain.dof(),
                                                     " values, got ", arm.park_joints_rad.size()));
    }
    if (arm.has_parallel_gripper) {
      const SimParallelGripperSpec& g = arm.gripper;
      RETURN_IF_ERROR(CheckPositive(g.stroke_m, absl::StrCat(field, ".gripper.stroke_m")));
      RETURN_IF_ERROR(CheckPositive(g.finger_length_m, absl::StrCat(field, ".gripper.finger_length_m")));
      RETURN_IF_ERROR(CheckPositive(g.finger_width_m, absl::StrCat(field, ".gripper.finger_width_m")));
      RETURN_IF_ERROR(
          CheckPositive(g.finger_thickness_m, absl::StrCat(field, ".gripper.finger_thickness_m")));
      RETURN_IF_ERROR(CheckPositive(g.settle_s, absl::StrCat(field, ".gripper.settle_s")));
    }
    int j = 0;
    for (const UrdfChainLink& link : chain.links) {
      if (!link.revolute) continue;
      const double q = arm.park_joints_rad[j];
      if (!std::isfinite(q) || (link.limited && (q < link.lower_rad || q > link.upper_rad))) {
        return absl::InvalidArgumentError(absl::StrCat(
            field, ".park_joints_rad[", j, "]: outside the limits of joint '", link.joint_name, "'"));
      }
      ++j;
    }
  }
  if (!config.fault_injection.arm.empty() && names.count(config.fault_injection.arm) == 0) {
    return absl::InvalidArgumentError(absl::StrCat("fault_injection.arm: no arm named '", config.fault_injection.arm,
                                                   "' (arms: ", absl::StrJoin(names, ", "), ")"));
  }
  if (config.fault_injection.after_rounds < 0) {
    return absl::InvalidArgumentError("fault_injection.after_rounds: must be >= 0");
  }
  RETURN_IF_ERROR(CheckBox(config.table, "table"));
  for (size_t i = 0; i < config.obstacles.size(); ++i) {
    RETURN_IF_ERROR(CheckBox(config.obstacles[i].box, absl::StrCat("obstacles[", i, "]")));
  }
  const SimCameraSpec& cam = config.camera;
  RETURN_IF_ERROR(CheckPose(cam.pose, "camera.pose"));
  if (cam.intrinsics.width_px <= 0 || cam.intrinsics.height_px <= 0 || cam.intrinsics.width_px > 4096 ||
      cam.intrinsics.height_px > 4096) {
    return absl::InvalidArgumentError("camera.intrinsics.width_px/height_px: must be in 1..4096");
  }
  RETURN_IF_ERROR(CheckPositive(cam.intrinsics.fx_px, "camera.intrinsics.fx_px"));
  RETURN_IF_ERROR(CheckPositive(cam.intrinsics.fy_px, "camera.intrinsics.fy_px"));
  if (std::abs(cam.intrinsics.fx_px - cam.intrinsics.fy_px) > 1e-9 * cam.intrinsics.fy_px) {
    return absl::InvalidArgumentError(
        "camera.intrinsics.fx_px: must equal fy_px (OpenGL renders square pixels)");
  }
  if (!std::isfinite(cam.intrinsics.cx_px) || !std::isfinite(cam.intrinsics.cy_px)) {
    return absl::InvalidArgumentError("camera.intrinsics.cx_px/cy_px: not finite");
  }
  RETURN_IF_ERROR(CheckPositive(cam.intrinsics.depth_min_m, "camera.intrinsics.depth_min_m"));
  if (!std::isfinite(cam.intrinsics.depth_max_m) ||
      cam.intrinsics.depth_max_m <= cam.intrinsics.depth_min_m) {
    return absl::InvalidArgumentError("camera.intrinsics.depth_max_m: must be finite and > depth_min_m");
  }
  if (!(cam.color_noise_stddev >= 0.0) || !(cam.depth_noise_stddev_m >= 0.0)) {
    return absl::InvalidArgumentError("camera.color_noise_stddev/depth_noise_stddev_m: must be >= 0");
  }
  const SimPhysicsOptions& ph = config.physics;
  RETURN_IF_ERROR(CheckPositive(ph.timestep_s, "physics.timestep_s"));
  RETURN_IF_ERROR(CheckPositive(ph.control_period_s, "physics.control_period_s"));
  const double ratio = ph.control_period_s / ph.timestep_s;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6) {
    return absl::InvalidArgumentError("physics.control_period_s: must be a whole multiple of timestep_s");
  }
  RETURN_IF_ERROR(CheckPositive(ph.feedback_period_s, "physics.feedback_period_s"));
  RETURN_IF_ERROR(CheckPositive(ph.joint_position_gain, "physics.joint_position_gain"));
  if (!(ph.joint_velocity_gain >= 0.0)) return absl::InvalidArgumentError("physics.joint_velocity_gain: must be >= 0");
  if (!(ph.joint_armature >= 0.0)) return absl::InvalidArgumentError("physics.joint_armature: must be >= 0");
  if (!(ph.joint_damping >= 0.0)) return absl::InvalidArgumentError("physics.joint_damping: must be >= 0");
  RETURN_IF_ERROR(CheckPositive(ph.suction_attach_distance_m, "physics.suction_attach_distance_m"));
  RETURN_IF_ERROR(CheckPositive(ph.settle_linear_speed_m_per_s, "physics.settle_linear_speed_m_per_s"));
  RETURN_IF_ERROR(
      CheckPositive(ph.settle_angular_speed_rad_per_s, "physics.settle_angular_speed_rad_per_s"));
  if (!(ph.settle_window_s >= 0.0)) return absl::InvalidArgumentError("physics.settle_window_s: must be >= 0");
  if (!(ph.max_settle_time_s >= 0.0)) return absl::InvalidArgumentError("physics.max_settle_time_s: must be >= 0");
  RETURN_IF_ERROR(CheckPositive(ph.max_round_duration_s, "physics.max_round_duration_s"));
  RETURN_IF_ERROR(CheckPositive(ph.stop_rest_speed_rad_per_s, "physics.stop_rest_speed_rad_per_s"));
  if (!(ph.stop_brake_damping_ratio >= 0.0) || !std::isfinite(ph.stop_brake_damping_ratio)) {
    return absl::InvalidArgumentError("physics.stop_brake_damping_ratio: must be finite and >= 0");
  }
  if (!(ph.max_stop_brake_s >= 0.0) || !std::isfinite(ph.max_stop_brake_s)) {
    return absl::InvalidArgumentError("physics.max_stop_brake_s: must be finite and >= 0");
  }
  RETURN_IF_ERROR(CheckPositive(ph.table_friction, "physics.table_friction"));
  RETURN_IF_ERROR(CheckPositive(ph.gripper_force_n, "physics.gripper_force_n"));
  if (ph.gripper_noslip_iterations < 0 || ph.gripper_noslip_iterations > 100) {
    return absl::InvalidArgumentError("physics.gripper_noslip_iterations: must be in 0..100");
  }
  RETURN_IF_ERROR(CheckPositive(ph.gripper_position_gain, "physics.gripper_position_gain"));
  RETURN_IF_ERROR(CheckPositive(ph.gripper_damping, "physics.gripper_damping"));
  RETURN_IF_ERROR(CheckPositive(ph.gripper_armature_kg, "physics.gripper_armature_kg"));
  RETURN_IF_ERROR(CheckPositive(ph.gripper_finger_mass_kg, "physics.gripper_finger_mass_kg"));
  RETURN_IF_ERROR(CheckPositive(ph.gripper_friction, "physics.gripper_friction"));
  if (!(ph.gripper_torsional_friction >= 0.0) || !std::isfinite(ph.gripper_torsional_friction)) {
    return absl::InvalidArgumentError("physics.gripper_torsional_friction: must be finite and >= 0");
  }
  return absl::OkStatus();
}

absl::Status ValidateObjects(const std::vector<SimObjectSpec>& objects) {
  std::set<std::string> ids;
  for (size_t i = 0; i < objects.size(); ++i) {
    const SimObjectSpec& o = objects[i];
    const std::string field = absl::StrCat("objects[", i, "]");
    if (o.id.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".id: empty"));
    if (!ids.insert(o.id).second) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".id: duplicate id '", o.id, "'"));
    }
    if (o.cloth.count != 0) {
      if (!o.movable)
        return absl::InvalidArgumentError(absl::StrCat(field, ".movable: a cloth must be movable"));
      RETURN_IF_ERROR(ClothBodyMjcf(o, static_cast<int>(i)).status());
    }
    if (o.boxes.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".boxes: at least one box"));
    for (size_t b = 0; b < o.boxes.size(); ++b) {
      RETURN_IF_ERROR(CheckBox(o.boxes[b], absl::StrCat(field, ".boxes[", b, "]")));
    }
    for (double c : o.rgba) {
      if (!(c >= 0.0 && c <= 1.0)) return absl::InvalidArgumentError(absl::StrCat(field, ".rgba: values in 0..1"));
    }
    RETURN_IF_ERROR(CheckPose(o.pose, absl::StrCat(field, ".pose")));
    if (o.movable) {
      RETURN_IF_ERROR(CheckPositive(o.mass_kg, absl::StrCat(field, ".mass_kg")));
      if (std::none_of(o.boxes.begin(), o.boxes.end(), [](const SimBox& b) { return b.collides; })) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".boxes: a movable object needs a colliding box"));
      }
    }
    if (o.movable) {
      RETURN_IF_ERROR(CheckPositive(o.friction, absl::StrCat(field, ".friction")));
    } else if (!std::isfinite(o.friction) || o.friction < 0.0) {
      // A fixture's own friction may be 0: MuJoCo uses the larger coefficient of a contact pair.
      return absl::InvalidArgumentError(absl::StrCat(field, ".friction: must be finite and >= 0"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> BuildMjcf(const SimWorldConfig& config, const std::vector<UrdfChain>& chains,
                                      const std::vector<SimObjectSpec>& objects) {
  RETURN_IF_ERROR(ValidateWorldConfig(config, chains));
  RETURN_IF_ERROR(ValidateObjects(objects));
  const SimPhysicsOptions& ph = config.physics;
  const SimCameraSpec& cam = config.camera;

  std::string xml;
  xml.reserve(32 * 1024);
  absl::StrAppend(&xml, "<mujoco model=\"exs2d_cell\">\n");
  absl::StrAppend(&xml, "  <compiler angle=\"radian\" inertiafromgeom=\"auto\" balanceinertia=\"true\"/>\n");
  // Euler: SimWorld splits each step (mj_step1/mj_step2) to add gravity compensation in between.
  // A cell with a parallel gripper also runs MuJoCo's no-slip solver (physics.gripper_noslip_iterations):
  // soft contacts otherwise let a pinched block creep between the pads under its steady weight (0.3 mm per
  // carry segment, 6 mm over a pick-and-place). Suction-only cells keep the plain solver.
  const bool any_gripper = std::any_of(config.arms.begin(), config.arms.end(),
                                       [](const SimArmSpec& arm) { return arm.has_parallel_gripper; });
  absl::StrAppend(
      &xml, "  <option timestep=\"", Num(ph.timestep_s),
      "\" gravity=\"0 0 -9.81\" integrator=\"Euler\" cone=\"elliptic\"",
      any_gripper ? absl::StrCat(" noslip_iterations=\"", ph.gripper_noslip_iterations, "\"") : "", "/>\n");
  // Constraint budget: a resting box has up to 4 contacts of 3 rows (elliptic cones), plus joint limits and
  // welds. MuJoCo 2.2.2 sizes its solver stack quadratically in njmax, so generous values cost hundreds of
  // megabytes and hundreds of milliseconds per reset; overflow only drops constraints (logged).
  int movable_boxes = 0;
  for (const SimObjectSpec& o : objects) {
    if (!o.movable) continue;
    if (o.cloth.count > 0) {
      // Each node rests on the table and, folded, on another node: about two contacts per node.
      movable_boxes += o.cloth.count * o.cloth.count / 2;
      continue;
    }
    for (const SimBox& b : o.boxes) movable_boxes += b.collides ? 1 : 0;
  }
  absl::StrAppend(&xml, "  <size njmax=\"", 250 + 24 * movable_boxes, "\" nconmax=\"", 60 + 8 * movable_boxes,
                  "\"/>\n");
  // extent 1: the visual near/far planes below are then in meters.
  absl::StrAppend(&xml, "  <statistic extent=\"1\" center=\"0.3 0 0.3\"/>\n");
  absl::StrAppend(
      &xml, "  <visual>\n    <global offwidth=\"", cam.intrinsics.width_px, "\" offheight=\"",
      cam.intrinsics.height_px, "\"/>\n    <quality shadowsize=\"0\" offsamples=\"0\"/>\n",
      "    <headlight ambient=\"0.4 0.4 0.4\" diffuse=\"0.6 0.6 0.6\" specular=\"0 0 0\" active=\"1\"/>\n",
      "    <map znear=\"", Num(cam.intrinsics.depth_min_m), "\" zfar=\"", Num(cam.intrinsics.depth_max_m),
      "\"/>\n  </visual>\n");
  // Contacts twice as stiff as MuJoCo's default (time constant 0.01 s >= 2 timesteps): a 4 cm block sinks
  // about 0.1 mm into the table instead of 0.4 mm, so heightmaps see the true height.
  absl::StrAppend(&xml, "  <default>\n    <joint armature=\"", Num(ph.joint_armature), "\" damping=\"",
                  Num(ph.joint_damping), "\"/>\n    <geom solref=\"", Num(std::max(0.01, 2.0 * ph.timestep_s)),
                  " 1\"/>\n  </default>\n");

  absl::StrAppend(&xml, "  <asset>\n");
  AppendMaterial(&xml, "floor", {0.1, 0.1, 0.1, 1.0});
  AppendMaterial(&xml, "table", {0.25, 0.25, 0.25, 1.0});
  AppendMaterial(&xml, "obstacle", {0.4, 0.4, 0.4, 1.0});
  AppendMaterial(&xml, "arm", {0.75, 0.75, 0.78, 1.0});
  AppendMaterial(&xml, "cup", {0.15, 0.15, 0.15, 1.0});
  for (size_t k = 0; k < objects.size(); ++k) AppendMaterial(&xml, absl::StrCat("m", k), objects[k].rgba);
  absl::StrAppend(&xml, "  </asset>\n");

  absl::StrAppend(&xml, "  <worldbody>\n");
  // A floor far below the table so that no camera ray sees empty space.
  const double floor_z = config.table.pose.position_m.z() - 0.5 * config.table.size_m.z() - 0.7;
  absl::StrAppend(&xml, "    <geom name=\"floor\" type=\"plane\" pos=\"0 0 ", Num(floor_z),
                  "\" size=\"10 10 0.1\" material=\"floor\" contype=\"0\" conaffinity=\"0\"/>\n");
  const std::string static_collision =
      absl::StrCat(" contype=\"", kBitStatic, "\" conaffinity=\"", kBitMovable, "\" friction=\"",
                   Num(ph.table_friction), " 0.005 0.0001\"");
  // The table collides through a plane on its top face: MuJoCo 2.2.2's box-box collider sometimes returns a
  // spurious deep contact between a small box and a much larger one (a 4 cm block on the 1.1 m table box was
  // launched on the first step). The box itself is only drawn. A plane collides over its whole infinite
  // extent, which matters only for an object pushed off the table edge.
  absl::StrAppend(&xml, "    <geom name=\"table\" type=\"box\" ", PoseAttrs(config.table.pose), " size=\"",
                  Vec(0.5 * config.table.size_m), "\" material=\"table\" contype=\"0\" conaffinity=\"0\"/>\n");
  {
    Pose top = config.table.pose;
    top.position_m += top.orientation.normalized() * Eigen::Vector3d(0.0, 0.0, 0.5 * config.table.size_m.z());
    absl::StrAppend(&xml, "    <geom name=\"table_top\" type=\"plane\" ", PoseAttrs(top), " size=\"",
                    Num(0.5 * config.table.size_m.x()), " ", Num(0.5 * config.table.size_m.y()),
                    " 0.1\" group=\"3\" material=\"table\"", static_collision, "/>\n");
  }
  for (size_t i = 0; i < config.obstacles.size(); ++i) {
    const SimBox& b = config.obstacles[i].box;
    absl::StrAppend(&xml, "    <geom name=\"obstacle", i, "\" type=\"box\" ", PoseAttrs(b.pose), " size=\"",
                    Vec(0.5 * b.size_m), "\" material=\"obstacle\"", static_collision, "/>\n");
  }
  // The render camera (SimRenderer sets the exact frustum itself; this element documents the pose).
  {
    const Eigen::Matrix3d r = cam.pose.orientation.normalized().toRotationMatrix();
    const Eigen::Vector3d x_axis = r.col(0);
    const Eigen::Vector3d y_axis = -r.col(1);  // MuJoCo cameras look along -z with y up
    const double fovy_deg =
        2.0 * std::atan(0.5 * cam.intrinsics.height_px / cam.intrinsics.fy_px) * 180.0 / M_PI;
    absl::StrAppend(&xml, "    <camera name=\"rgbd\" pos=\"", Vec(cam.pose.position_m), "\" xyaxes=\"", Vec(x_axis),
                    " ", Vec(y_axis), "\" fovy=\"", Num(fovy_deg), "\"/>\n");
  }
  for (size_t a = 0; a < chains.size(); ++a) {
    const SimArmSpec& arm = config.arms[a];
    absl::StrAppend(&xml, "    <body name=\"a", a, "_base\" ", PoseAttrs(arm.base_pose), ">\n");
    int joint_counter = 0;
    AppendArmBody(&xml, chains[a], arm.has_parallel_gripper ? &arm.gripper : nullptr, ph, static_cast<int>(a),
                  0, &joint_counter, 6);
    absl::StrAppend(&xml, "    </body>\n");
  }
  for (size_t k = 0; k < objects.size(); ++k) {
    const SimObjectSpec& o = objects[k];
    if (o.cloth.count > 0) {
      ASSIGN_OR_RETURN(std::string cloth, ClothBodyMjcf(o, static_cast<int>(k)));
      absl::StrAppend(&xml, cloth);
      continue;
    }
    absl::StrAppend(&xml, "    <body name=\"", MjcfNames::ObjectBody(static_cast<int>(k)), "\" ", PoseAttrs(o.pose),
                    ">\n");
    double volume = 0.0;
    for (const SimBox& b : o.boxes) volume += b.size_m.prod();
    if (o.movable) absl::StrAppend(&xml, "      <freejoint/>\n");
    std::string collision;
    if (o.movable) {
      collision = absl::StrCat(" contype=\"", kBitMovable, "\" conaffinity=\"", kBitMovable | kBitStatic | kBitArm,
                               "\"");
    } else {
      collision = absl::StrCat(" contype=\"", kBitStatic, "\" conaffinity=\"", kBitMovable, "\"");
    }
    for (size_t b = 0; b < o.boxes.size(); ++b) {
      const SimBox& box = o.boxes[b];
      absl::StrAppend(&xml, "      <geom name=\"o", k, "_g", b, "\" type=\"box\" ", PoseAttrs(box.pose), " size=\"",
                      Vec(0.5 * box.size_m), "\" material=\"m", k, "\"",
                      box.collides ? collision : std::string(" contype=\"0\" conaffinity=\"0\""), " friction=\"",
                      Num(o.friction), " 0.005 0.0001\"");
      // Mass spread over the boxes by volume, so the inertia follows the shape.
      if (o.movable) absl::StrAppend(&xml, " mass=\"", Num(o.mass_kg * box.size_m.prod() / volume), "\"");
      absl::StrAppend(&xml, "/>\n");
    }
    absl::StrAppend(&xml, "    </body>\n");
  }
  absl::StrAppend(&xml, "  </worldbody>\n");

  bool any_weld = false;
  std::string equality = "  <equality>\n";
  for (size_t a = 0; a < chains.size(); ++a) {
    if (config.arms[a].has_parallel_gripper) continue;  // friction grasps: no weld
    for (size_t k = 0; k < objects.size(); ++k) {
      if (!objects[k].movable) continue;
      any_weld = true;
      const int n = objects[k].cloth.count;
      for (int node = 0; node < n * n; ++node) {
        // A cloth: one weld per node, the node suction finds nearest the cup.
        absl::StrAppend(&equality, "    <weld name=\"",
                        MjcfNames::ClothNodeWeld(static_cast<int>(a), static_cast<int>(k), node),
                        "\" body1=\"", MjcfNames::ToolBody(static_cast<int>(a)), "\" body2=\"",
                        MjcfNames::ClothNodeBody(static_cast<int>(k), node / n, node % n),
                        "\" active=\"false\" solref=\"0.01 1\"/>\n");
      }
      if (n > 0) continue;
      // Inactive until suction grips; SimWorld then writes the current relative pose into eq_data.
      absl::StrAppend(&equality, "    <weld name=\"", MjcfNames::SuctionWeld(static_cast<int>(a), static_cast<int>(k)),
                      "\" body1=\"", MjcfNames::ToolBody(static_cast<int>(a)), "\" body2=\"",
                      MjcfNames::ObjectBody(static_cast<int>(k)), "\" active=\"false\" solref=\"0.01 1\"/>\n");
    }
  }
  // The two fingers of a gripper move as one linkage (finger 1 = finger 0), as the adaptive gripper's do: two
  // independent force-limited fingers would let a pinched object drift along the closing direction.
  for (size_t a = 0; a < chains.size(); ++a) {
    if (!config.arms[a].has_parallel_gripper) continue;
    any_weld = true;
    const int ai = static_cast<int>(a);
    absl::StrAppend(&equality, "    <joint name=\"a", ai, "_fingers\" joint1=\"",
                    MjcfNames::FingerJoint(ai, 1), "\" joint2=\"", MjcfNames::FingerJoint(ai, 0),
                    "\" polycoef=\"0 1 0 0 0\"/>\n");
  }
  absl::StrAppend(&equality, "  </equality>\n");
  if (any_weld) absl::StrAppend(&xml, equality);

  absl::StrAppend(&xml, "  <actuator>\n");
  for (size_t a = 0; a < chains.size(); ++a) {
    int j = 0;
    for (const UrdfChainLink& link : chains[a].links) {
      if (!link.revolute) continue;
      const int ai = static_cast<int>(a);
      absl::StrAppend(&xml, "    <position name=\"", MjcfNames::PositionActuator(ai, j), "\" joint=\"",
                      MjcfNames::Joint(ai, j), "\" kp=\"", Num(ph.joint_position_gain), "\"");
      if (link.limited) {
        absl::StrAppend(&xml, " ctrllimited=\"true\" ctrlrange=\"", Num(link.lower_rad), " ", Num(link.upper_rad), "\"");
      }
      if (link.effort_n_m > 0.0) {
        absl::StrAppend(&xml, " forcelimited=\"true\" forcerange=\"", Num(-link.effort_n_m), " ", Num(link.effort_n_m),
                        "\"");
      }
      absl::StrAppend(&xml, "/>\n");
      absl::StrAppend(&xml, "    <velocity name=\"", MjcfNames::VelocityActuator(ai, j), "\" joint=\"",
                      MjcfNames::Joint(ai, j), "\" kv=\"", Num(ph.joint_velocity_gain), "\"/>\n");
      ++j;
    }
    if (config.arms[a].has_parallel_gripper) {
      const int ai = static_cast<int>(a);
      for (int f = 0; f < 2; ++f) {
        absl::StrAppend(&xml, "    <position name=\"", MjcfNames::FingerActuator(ai, f), "\" joint=\"",
                        MjcfNames::FingerJoint(ai, f), "\" kp=\"", Num(ph.gripper_position_gain),
                        "\" ctrllimited=\"true\" ctrlrange=\"0 ", Num(0.5 * config.arms[a].gripper.stroke_m),
                        "\" forcelimited=\"true\" forcerange=\"", Num(-ph.gripper_force_n), " ",
                        Num(ph.gripper_force_n), "\"/>\n");
      }
    }
  }
  absl::StrAppend(&xml, "  </actuator>\n</mujoco>\n");
  return xml;
}

}  // namespace exs2d::arm_gateway::sim
