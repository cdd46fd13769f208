#include "services/arm_gateway/backends/sim/sim_world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/robot/piecewise_linear.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/sim/mjcf_builder.h"
#include "services/arm_gateway/backends/sim/sim_renderer_pool.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway::sim {
namespace {

constexpr double kTimeEpsilonS = 1e-9;
constexpr double kJointLimitToleranceRad = 1e-6;

Pose BodyPose(const mjData* d, int body) {
  Pose p;
  p.position_m = Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  p.orientation = Eigen::Quaterniond(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2],
                                     d->xquat[4 * body + 3]);
  return p;
}

// Distance from a point to the surface of a box geom (0 inside).
double PointToBoxGeomDistance(const mjModel* m, const mjData* d, int geom, const Eigen::Vector3d& point) {
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> rot(d->geom_xmat + 9 * geom);
  const Eigen::Vector3d centre(d->geom_xpos[3 * geom], d->geom_xpos[3 * geom + 1], d->geom_xpos[3 * geom + 2]);
  const Eigen::Vector3d local = rot.transpose() * (point - centre);
  const Eigen::Vector3d half(m->geom_size[3 * geom], m->geom_size[3 * geom + 1], m->geom_size[3 * geom + 2]);
  const Eigen::Vector3d clamped = local.cwiseMax(-half).cwiseMin(half);
  return (local - clamped).norm();
}

}  // namespace

SimWorld::SimWorld(const SimWorldConfig& config, std::vector<UrdfChain> chains)
    : config_(config), chains_(std::move(chains)) {}

SimWorld::~SimWorld() {
  absl::MutexLock lock(&mu_);
  SimRendererPool::Global().Give(std::move(renderer_));
}

absl::StatusOr<std::unique_ptr<SimWorld>> SimWorld::Create(const SimWorldConfig& config) {
  std::vector<UrdfChain> chains;
  for (size_t i = 0; i < config.arms.size(); ++i) {
    const SimArmSpec& arm = config.arms[i];
    absl::StatusOr<UrdfChain> chain = ParseUrdfChain(arm.urdf_xml, arm.base_link, arm.tool_frame);
    if (!chain.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("arms[", i, "]: ", chain.status().message()));
    }
    chains.push_back(*std::move(chain));
  }
  SimWorldConfig filled = config;
  for (size_t i = 0; i < filled.arms.size(); ++i) {
    if (!filled.arms[i].park_joints_rad.empty()) continue;
    // No home given: the middle of each joint's limits (as common/cell's CellModel does), 0 if unlimited.
    for (const UrdfChainLink& link : chains[i].links) {
      if (link.revolute)
        filled.arms[i].park_joints_rad.push_back(link.limited ? 0.5 * (link.lower_rad + link.upper_rad)
                                                              : 0.0);
    }
  }
  RETURN_IF_ERROR(ValidateWorldConfig(filled, chains));
  std::unique_ptr<SimWorld> world(new SimWorld(filled, std::move(chains)));
  {
    absl::MutexLock lock(&world->mu_);
    RETURN_IF_ERROR(world->RebuildLocked({}, 0));
  }
  return world;
}

absl::Status SimWorld::Reset(const std::vector<SimObjectSpec>& objects, std::uint64_t seed) {
  absl::MutexLock lock(&mu_);
  return RebuildLocked(objects, seed);
}

absl::Status SimWorld::RebuildLocked(const std::vector<SimObjectSpec>& objects, std::uint64_t seed) {
  ASSIGN_OR_RETURN(std::string xml, BuildMjcf(config_, chains_, objects));
  ASSIGN_OR_RETURN(MjModelPtr model, LoadMjcfFromString(xml));
  MjDataPtr data(mj_makeData(model.get()));
  if (!data) return absl::InternalError("mujoco: mj_makeData failed");
  const mjModel* m = model.get();

  auto id = [m](mjtObj type, const std::string& name) { return mj_name2id(m, type, name.c_str()); };
  std::vector<ArmRuntime> arms(config_.arms.size());
  for (size_t a = 0; a < arms.size(); ++a) {
    const int ai = static_cast<int>(a);
    ArmRuntime& rt = arms[a];
    rt.dof = chains_[a].dof();
    for (int j = 0; j < rt.dof; ++j) {
      const int joint = id(mjOBJ_JOINT, MjcfNames::Joint(ai, j));
      const int pos_act = id(mjOBJ_ACTUATOR, MjcfNames::PositionActuator(ai, j));
      const int vel_act = id(mjOBJ_ACTUATOR, MjcfNames::VelocityActuator(ai, j));
      if (joint < 0 || pos_act < 0 || vel_act < 0) return absl::InternalError("mujoco: generated arm element missing");
      rt.qpos_adr.push_back(m->jnt_qposadr[joint]);
      rt.dof_adr.push_back(m->jnt_dofadr[joint]);
      rt.position_actuator.push_back(pos_act);
      rt.velocity_actuator.push_back(vel_act);
    }
    rt.tool_body = id(mjOBJ_BODY, MjcfNames::ToolBody(ai));
    rt.tip_site = id(mjOBJ_SITE, MjcfNames::TipSite(ai));
    if (rt.tool_body < 0 || rt.tip_site < 0) return absl::InternalError("mujoco: generated tool element missing");
    rt.weld_per_object.assign(objects.size(), -1);
    const SimArmSpec& spec = config_.arms[a];
    rt.gripper = spec.has_parallel_gripper;
    rt.cloth_node_welds.assign(objects.size(), {});
    for (size_t k = 0; k < objects.size() && !rt.gripper; ++k) {
      const int n = objects[k].cloth.count;
      for (int node = 0; node < n * n; ++node) {
        rt.cloth_node_welds[k].push_back(
            id(mjOBJ_EQUALITY, MjcfNames::ClothNodeWeld(ai, static_cast<int>(k), node)));
        if (rt.cloth_node_welds[k].back() < 0)
          return absl::InternalError("mujoco: generated cloth weld missing");
      }
      if (objects[k].movable && n == 0) {
        rt.weld_per_object[k] = id(mjOBJ_EQUALITY, MjcfNames::SuctionWeld(ai, static_cast<int>(k)));
      }
    }
    if (rt.gripper) {
      rt.finger_open_m = 0.5 * spec.gripper.stroke_m;
      rt.gripper_settle_s = spec.gripper.settle_s;
      for (int f = 0; f < 2; ++f) {
        const int joint = id(mjOBJ_JOINT, MjcfNames::FingerJoint(ai, f));
        rt.finger_actuator[f] = id(mjOBJ_ACTUATOR, MjcfNames::FingerActuator(ai, f));
        rt.finger_geom[f] = id(mjOBJ_GEOM, MjcfNames::FingerGeom(ai, f));
        if (joint < 0 || rt.finger_actuator[f] < 0 || rt.finger_geom[f] < 0) {
          return absl::InternalError("mujoco: generated finger element missing");
        }
        rt.finger_qpos_adr[f] = m->jnt_qposadr[joint];
        // Every episode starts with the gripper open.
        data->qpos[rt.finger_qpos_adr[f]] = rt.finger_open_m;
        data->ctrl[rt.finger_actuator[f]] = rt.finger_open_m;
      }
    }
    rt.setpoint = config_.arms[a].park_joints_rad;
    for (int j = 0; j < rt.dof; ++j) {
      data->qpos[rt.qpos_adr[j]] = rt.setpoint[j];
      data->ctrl[rt.position_actuator[j]] = rt.setpoint[j];
      data->ctrl[rt.velocity_actuator[j]] = 0.0;
    }
  }
  std::vector<ObjectRuntime> object_rt(objects.size());
  for (size_t k = 0; k < objects.size(); ++k) {
    ObjectRuntime& rt = object_rt[k];
    const int n = objects[k].cloth.count;
    const int ki = static_cast<int>(k);
    rt.body = id(mjOBJ_BODY, n > 0 ? MjcfNames::ClothNodeBody(ki, n / 2, n / 2) : MjcfNames::ObjectBody(ki));
    if (rt.body < 0) return absl::InternalError("mujoco: generated object body missing");
    if (objects[k].movable) rt.dof_adr = m->jnt_dofadr[m->body_jntadr[rt.body]];
    for (int node = 0; node < n * n; ++node) {
      rt.cloth_nodes.push_back(id(mjOBJ_BODY, MjcfNames::ClothNodeBody(ki, node / n, node % n)));
      if (rt.cloth_nodes.back() < 0) return absl::InternalError("mujoco: generated cloth node missing");
    }
    for (int g = 0; g < m->ngeom; ++g) {
      const int body = m->geom_bodyid[g];
      if (body == rt.body ||
          std::find(rt.cloth_nodes.begin(), rt.cloth_nodes.end(), body) != rt.cloth_nodes.end()) {
        rt.geoms.push_back(g);
      }
    }
  }
  mj_forward(m, data.get());

  objects_ = objects;
  mjcf_ = std::move(xml);
  model_ = std::move(model);
  data_ = std::move(data);
  arms_ = std::move(arms);
  object_rt_ = std::move(object_rt);
  noise_rng_.seed(seed);
  renderer_needs_model_ = true;
  constraint_overflow_logged_ = false;
  completed_rounds_ = 0;
  fault_injected_ = false;
  PublishArmStatesLocked();
  return absl::OkStatus();
}

absl::Status SimWorld::ValidateCommandLocked(const RoundCommand& command) const {
  std::map<std::string, int> arm_index;
  for (size_t a = 0; a < config_.arms.size(); ++a) arm_index[config_.arms[a].name] = static_cast<int>(a);
  std::set<std::string> seen;
  double end = 0.0;
  for (size_t i = 0; i < command.trajectories.size(); ++i) {
    const ArmTrajectory& traj = command.trajectories[i];
    const std::string field = absl::StrCat("trajectories[", i, "]");
    auto it = arm_index.find(traj.arm);
    if (it == arm_index.end())
      return absl::NotFoundError(absl::StrCat(field, ".arm: unknown arm '", traj.arm, "'"));
    if (!seen.insert(traj.arm).second) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".arm: more than one trajectory for arm '", traj.arm, "'"));
    }
    if (traj.waypoints.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".waypoints: empty"));
    const UrdfChain& chain = chains_[it->second];
    const int dof = chain.dof();
    double previous = -1.0;
    for (size_t w = 0; w < traj.waypoints.size(); ++w) {
      const JointWaypoint& wp = traj.waypoints[w];
      const std::string wfield = absl::StrCat(field, ".waypoints[", w, "]");
      if (!std::isfinite(wp.time_s) || wp.time_s < 0.0) {
        return absl::InvalidArgumentError(absl::StrCat(wfield, ".time_s: must be finite and >= 0"));
      }
      if (wp.time_s <= previous) {
        return absl::InvalidArgumentError(absl::StrCat(wfield, ".time_s: times must be strictly increasing"));
      }
      previous = wp.time_s;
      if (static_cast<int>(wp.positions_rad.size()) != dof) {
        return absl::InvalidArgumentError(
            absl::StrCat(wfield, ".positions_rad: expected ", dof, " values, got ", wp.positions_rad.size()));
      }
      int j = 0;
      for (const UrdfChainLink& link : chain.links) {
        if (!link.revolute) continue;
        const double q = wp.positions_rad[j];
        if (!std::isfinite(q) || (link.limited && (q < link.lower_rad - kJointLimitToleranceRad ||
                                                   q > link.upper_rad + kJointLimitToleranceRad))) {
          return absl::InvalidArgumentError(
              absl::StrCat(wfield, ".positions_rad[", j, "]: outside the limits of joint '", link.joint_name, "'"));
        }
        ++j;
      }
    }
    end = std::max(end, previous);
  }
  for (size_t i = 0; i < command.suction_events.size(); ++i) {
    const SuctionEvent& ev = command.suction_events[i];
    const std::string field = absl::StrCat("suction_events[", i, "]");
    if (arm_index.find(ev.arm) == arm_index.end()) {
      return absl::NotFoundError(absl::StrCat(field, ".arm: unknown arm '", ev.arm, "'"));
    }
    if (!std::isfinite(ev.time_s) || ev.time_s < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".time_s: must be finite and >= 0"));
    }
    end = std::max(end, ev.time_s);
  }
  if (!std::isfinite(command.max_settle_time_s)) {
    return absl::InvalidArgumentError("max_settle_time_s: must be finite");
  }
  if (end > config_.physics.max_round_duration_s) {
    return absl::InvalidArgumentError(absl::StrCat("round: lasts ", end, " s, more than physics.max_round_duration_s = ",
                                                   config_.physics.max_round_duration_s));
  }
  return absl::OkStatus();
}

void SimWorld::ApplySetpointsLocked(double t, const std::vector<ArmPlan>& plans,
                                    const std::vector<bool>& has_plan, bool hold) {
  mjData* d = data_.get();
  for (size_t a = 0; a < arms_.size(); ++a) {
    ArmRuntime& rt = arms_[a];
    std::vector<double> velocity(rt.dof, 0.0);
    if (has_plan[a]) {
      const ArmPlan& plan = plans[a];
      const robot::KnotSpan span = robot::LocateKnotSpan(plan.times, t);
      const std::vector<double>& q0 = plan.points[span.before];
      const std::vector<double>& q1 = plan.points[span.after];
      for (int j = 0; j < rt.dof; ++j) {
        rt.setpoint[j] = q0[j] + span.fraction * (q1[j] - q0[j]);
        velocity[j] = span.before == span.after ? 0.0 : (q1[j] - q0[j]) / span.duration_s;
      }
    }
    for (int j = 0; j < rt.dof; ++j) {
      d->ctrl[rt.position_actuator[j]] = rt.setpoint[j];
      d->ctrl[rt.velocity_actuator[j]] = hold ? 0.0 : velocity[j];
    }
  }
}

void SimWorld::SetSuctionLocked(int arm, bool on) {
  ArmRuntime& rt = arms_[arm];
  rt.suction_on = on;
  if (rt.gripper) {
    for (int f = 0; f < 2; ++f) data_->ctrl[rt.finger_actuator[f]] = on ? 0.0 : rt.finger_open_m;
    if (!on) rt.held_object = -1;
    return;
  }
  if (!on) ReleaseLocked(arm);
}

void SimWorld::UpdateFingerGraspLocked(int arm) {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  ArmRuntime& rt = arms_[arm];
  rt.held_object = -1;
  if (!rt.suction_on) return;
  std::vector<int> touched(objects_.size(), 0);  // bit f: finger f touches the object
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    for (int f = 0; f < 2; ++f) {
      int other = -1;
      if (contact.geom1 == rt.finger_geom[f]) other = contact.geom2;
      if (contact.geom2 == rt.finger_geom[f]) other = contact.geom1;
      if (other < 0) continue;
      const int body = m->geom_bodyid[other];
      for (size_t k = 0; k < objects_.size(); ++k) {
        if (objects_[k].movable && object_rt_[k].body == body) touched[k] |= 1 << f;
      }
    }
  }
  for (size_t k = 0; k < objects_.size(); ++k) {
    if (touched[k] == 3) {
      rt.held_object = static_cast<int>(k);
      return;
    }
  }
}

void SimWorld::TryGripLocked(int arm) {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  ArmRuntime& rt = arms_[arm];
  const Eigen::Vector3d tip(d->site_xpos[3 * rt.tip_site], d->site_xpos[3 * rt.tip_site + 1],
                            d->site_xpos[3 * rt.tip_site + 2]);
  std::vector<bool> held(objects_.size(), false);
  std::vector<std::pair<int, int>> held_nodes;  // (cloth object, node) another cup holds
  for (const ArmRuntime& other : arms_) {
    // Two cups may share an object they pivot on (a tray by both handles) or a cloth (each by its own
    // node); any other grip is one arm's alone.
    if (other.held_object < 0) continue;
    const SimObjectSpec& object = objects_[other.held_object];
    if (object.cloth.count > 0) {
      held_nodes.emplace_back(other.held_object, other.held_node);
    } else if (!object.suction_pivots) {
      held[other.held_object] = true;
    }
  }
  int best = -1;
  int best_node = -1;
  double best_distance = config_.physics.suction_attach_distance_m;
  for (size_t k = 0; k < objects_.size(); ++k) {
    if (!objects_[k].movable || held[k]) continue;
    const std::vector<int>& nodes = object_rt_[k].cloth_nodes;
    if (!nodes.empty()) {
      // A cloth: the node whose sphere is nearest the tip (its own node, not one the other cup holds).
      for (size_t node = 0; node < nodes.size(); ++node) {
        if (std::find(held_nodes.begin(), held_nodes.end(),
                      std::make_pair(static_cast<int>(k), static_cast<int>(node))) != held_nodes.end())
          continue;
        const Eigen::Vector3d centre(d->xpos[3 * nodes[node]], d->xpos[3 * nodes[node] + 1],
                                     d->xpos[3 * nodes[node] + 2]);
        const double distance = std::max(0.0, (tip - centre).norm() - objects_[k].cloth.node_radius_m);
        if (distance <= best_distance) {
          best_distance = distance;
          best = static_cast<int>(k);
          best_node = static_cast<int>(node);
        }
      }
      continue;
    }
    for (int g : object_rt_[k].geoms) {
      const double distance = PointToBoxGeomDistance(m, d, g, tip);
      if (distance <= best_distance) {
        best_distance = distance;
        best = static_cast<int>(k);
        best_node = -1;
      }
    }
  }
  if (best >= 0) AttachLocked(arm, best, best_node);
}

void SimWorld::AttachLocked(int arm, int object, int node) {
  mjModel* m = model_.get();
  const mjData* d = data_.get();
  ArmRuntime& rt = arms_[arm];
  const int weld = node >= 0 ? rt.cloth_node_welds[object][node] : rt.weld_per_object[object];
  if (weld < 0) return;
  // Weld data (MuJoCo 2.2.2): anchor on body2 (3), body2's pose in body1's frame (pos 3, quat 4), torquescale.
  const Pose tool = BodyPose(d, rt.tool_body);
  const Pose obj = BodyPose(d, node >= 0 ? object_rt_[object].cloth_nodes[node] : object_rt_[object].body);
  const Eigen::Quaterniond rel_quat = (tool.orientation.conjugate() * obj.orientation).normalized();
  // The welded point: the object's origin for a rigid grip; the cup tip for a pivoting one, whose
  // orientation rows are then scaled to nothing (torquescale 0), leaving a ball joint at the tip.
  const bool pivots = objects_[object].suction_pivots;
  const Eigen::Vector3d tip(d->site_xpos[3 * rt.tip_site], d->site_xpos[3 * rt.tip_site + 1],
                            d->site_xpos[3 * rt.tip_site + 2]);
  const Eigen::Vector3d welded_point = pivots ? tip : obj.position_m;
  const Eigen::Vector3d anchor = obj.orientation.conjugate() * (welded_point - obj.position_m);
  const Eigen::Vector3d rel_pos = tool.orientation.conjugate() * (welded_point - tool.position_m);
  mjtNum* eq = m->eq_data + static_cast<size_t>(weld) * mjNEQDATA;
  eq[0] = anchor.x();
  eq[1] = anchor.y();
  eq[2] = anchor.z();
  eq[3] = rel_pos.x();
  eq[4] = rel_pos.y();
  eq[5] = rel_pos.z();
  eq[6] = rel_quat.w();
  eq[7] = rel_quat.x();
  eq[8] = rel_quat.y();
  eq[9] = rel_quat.z();
  eq[10] = pivots ? 0.0 : 1.0;
  m->eq_active[weld] = 1;
  rt.held_object = object;
  rt.held_node = node;
}

void SimWorld::ReleaseLocked(int arm) {
  ArmRuntime& rt = arms_[arm];
  if (rt.held_object < 0) return;
  const int weld = rt.held_node >= 0 ? rt.cloth_node_welds[rt.held_object][rt.held_node]
                                     : rt.weld_per_object[rt.held_object];
  if (weld >= 0) model_->eq_active[weld] = 0;
  rt.held_object = -1;
  rt.held_node = -1;
}

void SimWorld::PhysicsStepLocked(const BrakeTorques* brake) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_step1(m, d);
  // Gravity and Coriolis compensation on the arm joints (qfrc_bias is fresh after mj_step1), plus the
  // brake's torque (per dof, viscous up to the joint's torque limit) while stopping.
  for (const ArmRuntime& rt : arms_) {
    for (int dof : rt.dof_adr) {
      double brake_torque = 0.0;
      if (brake != nullptr) {
        const double limit = brake->limit_n_m[dof];
        brake_torque = std::clamp(brake->damping[dof] * d->qvel[dof], -limit, limit);
      }
      d->qfrc_applied[dof] = d->qfrc_bias[dof] - brake_torque;
    }
  }
  mj_step2(m, d);
}

bool SimWorld::AtRestLocked() const {
  const mjData* d = data_.get();
  const SimPhysicsOptions& ph = config_.physics;
  for (size_t k = 0; k < objects_.size(); ++k) {
    const int adr = object_rt_[k].dof_adr;
    if (adr < 0) continue;
    const Eigen::Map<const Eigen::Vector3d> lin(d->qvel + adr);
    const Eigen::Map<const Eigen::Vector3d> ang(d->qvel + adr + 3);
    if (lin.norm() > ph.settle_linear_speed_m_per_s || ang.norm() > ph.settle_angular_speed_rad_per_s) return false;
    // A cloth's nodes move on their joints (no free joint each): every node under the linear speed bound.
    for (int node : object_rt_[k].cloth_nodes) {
      mjtNum velocity[6];
      mj_objectVelocity(model_.get(), d, mjOBJ_BODY, node, velocity, 0);
      if (Eigen::Map<const Eigen::Vector3d>(velocity + 3).norm() > ph.settle_linear_speed_m_per_s)
        return false;
    }
  }
  for (const ArmRuntime& rt : arms_) {
    for (int dof : rt.dof_adr) {
      if (std::abs(d->qvel[dof]) > ph.settle_angular_speed_rad_per_s) return false;
    }
  }
  return true;
}

absl::Status SimWorld::CheckPhysicsLocked() {
  const mjData* d = data_.get();
  if (d->warning[mjWARN_BADQACC].number > 0 || !std::isfinite(d->qpos[0])) {
    return absl::InternalError("mujoco: the simulation diverged (bad accelerations); reset the world");
  }
  if ((d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0) &&
      !constraint_overflow_logged_) {
    constraint_overflow_logged_ = true;
    spdlog::warn("sim: constraint buffer full ({} contacts); some contacts are ignored", d->ncon);
  }
  return absl::OkStatus();
}

absl::StatusOr<double> SimWorld::BrakeLocked() {
  mjData* d = data_.get();
  const SimPhysicsOptions& ph = config_.physics;
  for (ArmRuntime& rt : arms_) {
    rt.moving = false;
    for (int j = 0; j < rt.dof; ++j) {
      rt.setpoint[j] = d->qpos[rt.qpos_adr[j]];
      d->ctrl[rt.position_actuator[j]] = rt.setpoint[j];
      d->ctrl[rt.velocity_actuator[j]] = 0.0;
    }
  }
  PublishArmStatesLocked();  // readers see the stop (moving = false) while the arms brake
  auto fastest = [&] {
    double speed = 0.0;
    for (const ArmRuntime& rt : arms_) {
      for (int dof : rt.dof_adr) speed = std::max(speed, std::abs(d->qvel[dof]));
    }
    return speed;
  };
  // Brake damping per joint: stop_brake_damping_ratio times the critical damping of the joint's position
  // loop (kp on the joint's effective inertia, the diagonal of the mass matrix here), kept within what
  // explicit Euler integrates stably (c dt / M < 1), its torque capped at the joint's effort limit (the
  // position actuator's force range) as the Pro 630's drives are.
  const mjModel* m = model_.get();
  BrakeTorques brake;
  brake.damping.assign(static_cast<size_t>(m->nv), 0.0);
  brake.limit_n_m.assign(static_cast<size_t>(m->nv), 0.0);
  for (const ArmRuntime& rt : arms_) {
    for (int j = 0; j < rt.dof; ++j) {
      const int dof = rt.dof_adr[j];
      const int act = rt.position_actuator[j];
      const double inertia = d->qM[m->dof_Madr[dof]];
      const double wanted = 2.0 * ph.stop_brake_damping_ratio * std::sqrt(ph.joint_position_gain * inertia) -
                            ph.joint_velocity_gain - ph.joint_damping;
      brake.damping[dof] = std::clamp(wanted, 0.0, 0.9 * inertia / ph.timestep_s);
      brake.limit_n_m[dof] = m->actuator_forcelimited[act] ? m->actuator_forcerange[2 * act + 1]
                                                           : std::numeric_limits<double>::infinity();
    }
  }
  const double start = d->time;
  while (fastest() > ph.stop_rest_speed_rad_per_s && d->time - start < ph.max_stop_brake_s - kTimeEpsilonS) {
    // The servo holds each joint where the brake has brought it so far, not where the stop found it: a
    // setpoint frozen at the stop instant pulls the arm back across its stopping distance and, damped this
    // hard, creeps there for a hundred milliseconds after the motion itself has stopped.
    for (const ArmRuntime& rt : arms_) {
      for (int j = 0; j < rt.dof; ++j) d->ctrl[rt.position_actuator[j]] = d->qpos[rt.qpos_adr[j]];
    }
    PhysicsStepLocked(&brake);
    RETURN_IF_ERROR(CheckPhysicsLocked());
  }
  const double braked = d->time - start;
  // The arms are at rest (within stop_rest_speed_rad_per_s): report them so, not with the last residual
  // velocities of the brake (nothing steps the world again until the next round), and hold where each arm
  // came to rest (not where the stop found it), so that nothing creeps back afterwards.
  for (ArmRuntime& rt : arms_) {
    for (int j = 0; j < rt.dof; ++j) {
      d->qvel[rt.dof_adr[j]] = 0.0;
      rt.setpoint[j] = d->qpos[rt.qpos_adr[j]];
      d->ctrl[rt.position_actuator[j]] = rt.setpoint[j];
    }
  }
  return braked;
}

absl::StatusOr<RoundResult> SimWorld::ExecuteRound(const RoundCommand& command, const ProgressCallback& progress,
                                                   const std::atomic<bool>* stop) {
  absl::MutexLock lock(&mu_);
  if (stop_latched_.load()) return absl::FailedPreconditionError("sim: the world is e-stopped (stop latch set)");
  RETURN_IF_ERROR(ValidateCommandLocked(command));
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const SimPhysicsOptions& ph = config_.physics;

  std::map<std::string, int> arm_index;
  for (size_t a = 0; a < config_.arms.size(); ++a) arm_index[config_.arms[a].name] = static_cast<int>(a);
  std::vector<ArmPlan> plans(arms_.size());
  std::vector<bool> has_plan(arms_.size(), false);
  double command_end = 0.0;
  for (const ArmTrajectory& traj : command.trajectories) {
    const int a = arm_index.at(traj.arm);
    if (arms_[a].faulted) {
      return absl::FailedPreconditionError(
          absl::StrCat("sim: arm ", traj.arm, " is faulted (", arms_[a].fault_reason, "); reset the world"));
    }
  }
  for (const ArmTrajectory& traj : command.trajectories) {
    const int a = arm_index.at(traj.arm);
    ArmPlan& plan = plans[a];
    if (traj.waypoints.front().time_s > 0.0) {
      // Ramp from where the arm is now.
      std::vector<double> current(arms_[a].dof);
      for (int j = 0; j < arms_[a].dof; ++j) current[j] = d->qpos[arms_[a].qpos_adr[j]];
      plan.times.push_back(0.0);
      plan.points.push_back(std::move(current));
    }
    for (const JointWaypoint& wp : traj.waypoints) {
      plan.times.push_back(wp.time_s);
      plan.points.push_back(wp.positions_rad);
    }
    has_plan[a] = true;
    command_end = std::max(command_end, plan.times.back());
  }
  // Fault injection: the first round after `after_rounds` completed ones in which the arm moves.
  int fault_arm = -1;
  double fault_time = 0.0;
  const SimFaultInjection& injection = config_.fault_injection;
  if (!injection.arm.empty() && !fault_injected_ && completed_rounds_ >= injection.after_rounds) {
    const int a = arm_index.at(injection.arm);
    if (has_plan[a]) {
      fault_arm = a;
      fault_time = 0.5 * (plans[a].times.front() + plans[a].times.back());
    }
  }
  for (size_t a = 0; a < arms_.size(); ++a) arms_[a].moving = has_plan[a];
  std::vector<SuctionEvent> events = command.suction_events;
  std::stable_sort(events.begin(), events.end(),
                   [](const SuctionEvent& x, const SuctionEvent& y) { return x.time_s < y.time_s; });
  // A gripper left closed opens before a round whose first event on it is a close (before the descent).
  for (size_t a = 0; a < arms_.size(); ++a) {
    if (!arms_[a].gripper || !arms_[a].suction_on) continue;
    const auto first = std::find_if(events.begin(), events.end(),
                                    [&](const SuctionEvent& e) { return e.arm == config_.arms[a].name; });
    if (first != events.end() && first->on)
      events.insert(events.begin(), SuctionEvent{0.0, first->arm, false});
  }
  if (!events.empty()) command_end = std::max(command_end, events.back().time_s);

  const int steps_per_control = std::max(1, static_cast<int>(std::lround(ph.control_period_s / ph.timestep_s)));
  const double dt = m->opt.timestep;
  const double settle_bound = command.max_settle_time_s >= 0.0 ? command.max_settle_time_s : ph.max_settle_time_s;
  const double deadline = command_end + settle_bound;
  auto report = [&](double t) {
    if (!progress) return;
    RoundProgress p;
    p.round_time_s = t;
    for (size_t a = 0; a < arms_.size(); ++a) p.arms.push_back(ArmStateLocked(static_cast<int>(a)));
    progress(p);
  };

  RoundResult result;
  size_t next_event = 0;
  double next_feedback = 0.0;
  double rest_since = -1.0;
  double stop_time = -1.0;
  // The trajectories' clock `tau` runs with simulated time `t` except while a gripper tool event holds it
  // (held_steps physics steps so far); without grippers tau == t exactly.
  std::int64_t held_steps = 0;
  double hold_until = -1.0;
  for (std::int64_t step = 0;; ++step) {
    const double t = static_cast<double>(step) * dt;
    const double tau = static_cast<double>(step - held_steps) * dt;
    const bool holding = t + kTimeEpsilonS < hold_until;
    if (step % steps_per_control == 0) {
      if (fault_arm >= 0 && tau + kTimeEpsilonS >= fault_time) {
        // The arm stops where it is and lets go, like a drive fault cutting the pump.
        ArmRuntime& rt = arms_[fault_arm];
        has_plan[fault_arm] = false;
        for (int j = 0; j < rt.dof; ++j) rt.setpoint[j] = d->qpos[rt.qpos_adr[j]];
        SetSuctionLocked(fault_arm, false);
        rt.moving = false;
        rt.faulted = true;
        rt.fault_reason = absl::StrFormat(
            "injected fault (sim.fault_injection): arm %s faulted at t = %.3f s of its round after %d completed "
            "rounds; it holds and dropped what it held until the world is reset",
            config_.arms[fault_arm].name, t, completed_rounds_);
        fault_injected_ = true;
        fault_arm = -1;
      }
      ApplySetpointsLocked(tau, plans, has_plan, holding);
      for (size_t a = 0; a < arms_.size(); ++a) {
        if (has_plan[a]) arms_[a].moving = tau + kTimeEpsilonS < plans[a].times.back();
      }
      while (!holding && next_event < events.size() && events[next_event].time_s <= tau + kTimeEpsilonS) {
        const int a = arm_index.at(events[next_event].arm);
        if (!arms_[a].faulted) {
          SetSuctionLocked(a, events[next_event].on);
          if (arms_[a].gripper) hold_until = std::max(hold_until, t + arms_[a].gripper_settle_s);
        }
        ++next_event;
      }
      for (size_t a = 0; a < arms_.size(); ++a) {
        if (arms_[a].gripper) {
          UpdateFingerGraspLocked(static_cast<int>(a));
        } else if (arms_[a].suction_on && arms_[a].held_object < 0) {
          TryGripLocked(static_cast<int>(a));
        }
      }
      PublishArmStatesLocked();
      if (t + kTimeEpsilonS >= next_feedback) {
        report(t);
        while (next_feedback <= t + kTimeEpsilonS) next_feedback += ph.feedback_period_s;
      }
      const bool command_done = tau + kTimeEpsilonS >= command_end && next_event == events.size() &&
                                t + kTimeEpsilonS >= hold_until;
      if (command_done) {
        if (AtRestLocked()) {
          if (rest_since < 0.0) rest_since = t;
          if (t - rest_since + kTimeEpsilonS >= ph.settle_window_s) {
            result.settled = true;
            result.duration_s = t;
            break;
          }
        } else {
          rest_since = -1.0;
        }
        if (tau + kTimeEpsilonS >= deadline) {
          result.duration_s = t;
          break;
        }
      }
    }
    if ((stop != nullptr && stop->load(std::memory_order_relaxed)) || stop_latched_.load(std::memory_order_relaxed)) {
      // Hold the measured joints from here on; the arms brake to rest on the real dynamics.
      result.stopped = true;
      ASSIGN_OR_RETURN(result.stop_to_rest_s, BrakeLocked());
      result.duration_s = t + result.stop_to_rest_s;
      stop_time = t;
      break;
    }
    PhysicsStepLocked();
    RETURN_IF_ERROR(CheckPhysicsLocked());
    if (t + kTimeEpsilonS < hold_until) ++held_steps;
  }
  for (ArmRuntime& rt : arms_) rt.moving = false;
  // The command's end on the simulated clock: its last time plus the time grippers held the clock.
  result.motion_time_s = std::min(stop_time >= 0.0 ? stop_time : result.duration_s,
                                  command_end + static_cast<double>(held_steps) * dt);
  result.settle_time_s = result.duration_s - result.motion_time_s;
  ++completed_rounds_;
  // Make sure the kinematics the caller reads match the final state.
  mj_forward(m, d);
  PublishArmStatesLocked();
  report(result.duration_s);
  for (size_t a = 0; a < arms_.size(); ++a) result.arms.push_back(ArmStateLocked(static_cast<int>(a)));
  return result;
}

ArmState SimWorld::ArmStateLocked(int arm) const {
  const mjData* d = data_.get();
  const ArmRuntime& rt = arms_[arm];
  ArmState s;
  s.name = config_.arms[arm].name;
  for (int j = 0; j < rt.dof; ++j) {
    s.positions_rad.push_back(d->qpos[rt.qpos_adr[j]]);
    s.velocities_rad_per_s.push_back(d->qvel[rt.dof_adr[j]]);
  }
  s.tool_pose = BodyPose(d, rt.tool_body);
  s.suction_on = rt.suction_on;
  if (rt.held_object >= 0) s.held_object_id = objects_[rt.held_object].id;
  s.moving = rt.moving;
  s.faulted = rt.faulted;
  s.fault_reason = rt.fault_reason;
  return s;
}

void SimWorld::PublishArmStatesLocked() {
  std::vector<ArmState> states;
  states.reserve(arms_.size());
  for (size_t a = 0; a < arms_.size(); ++a) states.push_back(ArmStateLocked(static_cast<int>(a)));
  absl::MutexLock lock(&snapshot_mu_);
  arm_snapshot_.swap(states);
}

ObjectState SimWorld::ObjectStateLocked(int object) const {
  const mjData* d = data_.get();
  const ObjectRuntime& rt = object_rt_[object];
  ObjectState s;
  s.id = objects_[object].id;
  s.movable = objects_[object].movable;
  s.pose = BodyPose(d, rt.body);
  // A cloth's frame is its centre node's lowered by the node radius (its bottom, as every object's).
  s.pose.position_m.z() -= objects_[object].cloth.count > 0 ? objects_[object].cloth.node_radius_m : 0.0;
  if (rt.dof_adr >= 0) {
    s.linear_velocity_m_per_s = Eigen::Map<const Eigen::Vector3d>(d->qvel + rt.dof_adr);
    // Free-joint angular velocity is in the body frame.
    s.angular_velocity_rad_per_s = s.pose.orientation * Eigen::Map<const Eigen::Vector3d>(d->qvel + rt.dof_adr + 3);
  }
  return s;
}

std::vector<ArmState> SimWorld::ArmStates() const {
  absl::MutexLock lock(&snapshot_mu_);
  return arm_snapshot_;
}

absl::StatusOr<ArmState> SimWorld::GetArmState(absl::string_view arm) const {
  absl::MutexLock lock(&snapshot_mu_);
  for (const ArmState& state : arm_snapshot_) {
    if (state.name == arm) return state;
  }
  return absl::NotFoundError(absl::StrCat("arm: no arm named '", arm, "'"));
}

std::vector<ObjectState> SimWorld::ObjectStates() const {
  absl::MutexLock lock(&mu_);
  std::vector<ObjectState> states;
  for (size_t k = 0; k < objects_.size(); ++k) states.push_back(ObjectStateLocked(static_cast<int>(k)));
  for (size_t k = 0; k < objects_.size(); ++k) {
    for (int corner = 0; corner < 4; ++corner) {
      if (!objects_[k].cloth.corner_state_ids[corner].empty()) {
        states.push_back(ClothCornerStateLocked(static_cast<int>(k), corner));
      }
    }
  }
  return states;
}

ObjectState SimWorld::ClothCornerStateLocked(int object, int corner) const {
  const int n = objects_[object].cloth.count;
  const int i = corner >= 2 ? n - 1 : 0;
  const int j = corner % 2 == 1 ? n - 1 : 0;
  const int body = object_rt_[object].cloth_nodes[i * n + j];
  ObjectState s;
  s.id = objects_[object].cloth.corner_state_ids[corner];
  s.movable = true;
  s.pose = BodyPose(data_.get(), body);
  mjtNum velocity[6];
  mj_objectVelocity(model_.get(), data_.get(), mjOBJ_BODY, body, velocity, 0);
  s.angular_velocity_rad_per_s = Eigen::Map<const Eigen::Vector3d>(velocity);
  s.linear_velocity_m_per_s = Eigen::Map<const Eigen::Vector3d>(velocity + 3);
  return s;
}

absl::StatusOr<ObjectState> SimWorld::GetObjectState(absl::string_view object_id) const {
  absl::MutexLock lock(&mu_);
  for (size_t k = 0; k < objects_.size(); ++k) {
    if (objects_[k].id == object_id) return ObjectStateLocked(static_cast<int>(k));
    for (int corner = 0; corner < 4; ++corner) {
      if (!object_id.empty() && objects_[k].cloth.corner_state_ids[corner] == object_id) {
        return ClothCornerStateLocked(static_cast<int>(k), corner);
      }
    }
  }
  return absl::NotFoundError(absl::StrCat("object: no object with id '", object_id, "'"));
}

std::vector<SimArmInfo> SimWorld::ArmInfos() const {
  std::vector<SimArmInfo> infos;
  for (size_t a = 0; a < config_.arms.size(); ++a) {
    SimArmInfo info;
    info.name = config_.arms[a].name;
    info.park_joints_rad = config_.arms[a].park_joints_rad;
    info.base_pose = config_.arms[a].base_pose;
    for (const UrdfChainLink& link : chains_[a].links) {
      if (!link.revolute) continue;
      info.joint_names.push_back(link.joint_name);
      info.lower_limits_rad.push_back(link.lower_rad);
      info.upper_limits_rad.push_back(link.upper_rad);
      info.max_velocities_rad_per_s.push_back(link.velocity_rad_per_s);
    }
    infos.push_back(std::move(info));
  }
  return infos;
}

double SimWorld::sim_time_s() const {
  absl::MutexLock lock(&mu_);
  return data_->time;
}

std::string SimWorld::mjcf() const {
  absl::MutexLock lock(&mu_);
  return mjcf_;
}

absl::StatusOr<RgbdFrame> SimWorld::Capture() {
  absl::MutexLock lock(&mu_);
  return CaptureLocked(config_.camera);
}

absl::StatusOr<RgbdFrame> SimWorld::CaptureWith(const SimCameraSpec& camera) {
  absl::MutexLock lock(&mu_);
  if (camera.intrinsics.width_px > config_.camera.intrinsics.width_px ||
      camera.intrinsics.height_px > config_.camera.intrinsics.height_px || camera.intrinsics.width_px <= 0 ||
      camera.intrinsics.height_px <= 0) {
    return absl::InvalidArgumentError("camera: size must be within the configured camera's");
  }
  if (!(camera.intrinsics.fx_px > 0.0) ||
      std::abs(camera.intrinsics.fx_px - camera.intrinsics.fy_px) > 1e-9 * camera.intrinsics.fy_px) {
    return absl::InvalidArgumentError("camera.intrinsics.fx_px: must be > 0 and equal fy_px");
  }
  if (!(camera.intrinsics.depth_min_m > 0.0) ||
      !(camera.intrinsics.depth_max_m > camera.intrinsics.depth_min_m)) {
    return absl::InvalidArgumentError("camera.intrinsics: need 0 < depth_min_m (near) < depth_max_m (far)");
  }
  return CaptureLocked(camera);
}

absl::StatusOr<RgbdFrame> SimWorld::CaptureLocked(const SimCameraSpec& camera) {
  if (!renderer_) {
    renderer_ = SimRendererPool::Global().Take(config_.camera.intrinsics.width_px,
                                               config_.camera.intrinsics.height_px);
    if (!renderer_) {
      ASSIGN_OR_RETURN(renderer_, SimRenderer::Create(config_.camera.intrinsics.width_px,
                                                      config_.camera.intrinsics.height_px));
    }
    renderer_needs_model_ = true;
  }
  if (renderer_needs_model_) {
    RETURN_IF_ERROR(renderer_->SetModel(model_.get()));
    renderer_needs_model_ = false;
  }
  return renderer_->Render(model_.get(), data_.get(), camera, &noise_rng_);
}

}  // namespace exs2d::arm_gateway::sim
