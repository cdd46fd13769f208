#include "services/coordinator/coordinator_config.h"

#include <cstdint>

#include "common/status/status_macros.h"

namespace exs2d::coordinator {

absl::StatusOr<CoordinatorConfig> ReadCoordinatorConfig(ConfigReader& reader) {
  CoordinatorConfig config;
  RoundPlannerOptions& p = config.options.planner;
  ASSIGN_OR_RETURN(config.cell_path, reader.GetString("cell", config.cell_path));
  ASSIGN_OR_RETURN(config.collision_padding_m,
                   reader.GetDouble("collision_padding_m", 0.0, 0.1, config.collision_padding_m));
  ASSIGN_OR_RETURN(p.approach_height_m,
                   reader.GetDouble("motion.approach_height_m", 0.01, 0.5, p.approach_height_m));
  ASSIGN_OR_RETURN(p.support_clearance_m,
                   reader.GetDouble("motion.support_clearance_m", 0.0, 0.05, p.support_clearance_m));
  ASSIGN_OR_RETURN(p.gripper_dwell_s,
                   reader.GetDouble("motion.gripper_dwell_s", 0.0, 5.0, p.gripper_dwell_s));
  ASSIGN_OR_RETURN(p.speed_scale, reader.GetDouble("motion.speed_scale", 0.05, 1.0, p.speed_scale));
  ASSIGN_OR_RETURN(p.return_to_park, reader.GetBool("motion.return_to_park", p.return_to_park));
  ASSIGN_OR_RETURN(int64_t candidates,
                   reader.GetInt("motion.max_motion_candidates", 1, 20, p.max_motion_candidates));
  p.max_motion_candidates = static_cast<int>(candidates);
  ASSIGN_OR_RETURN(p.stagger_distance_m,
                   reader.GetDouble("motion.stagger_distance_m", 0.0, 1.0, p.stagger_distance_m));
  // One object carried by both arms, and a cloth folded by both (joint_carry.h).
  ASSIGN_OR_RETURN(p.joint_carry_max_speed_mps, reader.GetDouble("motion.joint_carry_max_speed_mps", 0.0, 1.0,
                                                                 p.joint_carry_max_speed_mps));
  ASSIGN_OR_RETURN(p.joint_carry_max_accel_mps2, reader.GetDouble("motion.joint_carry_max_accel_mps2", 0.0,
                                                                  10.0, p.joint_carry_max_accel_mps2));
  ASSIGN_OR_RETURN(p.fold_lift_m, reader.GetDouble("motion.fold_lift_m", 0.002, 0.1, p.fold_lift_m));
  ASSIGN_OR_RETURN(p.fold_arc_height_m,
                   reader.GetDouble("motion.fold_arc_height_m", 0.0, 0.3, p.fold_arc_height_m));
  ASSIGN_OR_RETURN(p.relay.clearance_m, reader.GetDouble("relay.clearance_m", 0.0, 0.2, p.relay.clearance_m));
  ASSIGN_OR_RETURN(p.relay.grid_step_m,
                   reader.GetDouble("relay.grid_step_m", 0.002, 0.1, p.relay.grid_step_m));
  ASSIGN_OR_RETURN(int64_t relay_candidates,
                   reader.GetInt("relay.max_ik_candidates", 1, 1000, p.relay.max_ik_candidates));
  p.relay.max_ik_candidates = static_cast<int>(relay_candidates);
  ASSIGN_OR_RETURN(p.joint.timeout_s, reader.GetDouble("planner.timeout_s", 0.01, 10.0, p.joint.timeout_s));
  ASSIGN_OR_RETURN(p.joint.simplify_timeout_s,
                   reader.GetDouble("planner.simplify_timeout_s", 0.0, 5.0, p.joint.simplify_timeout_s));
  ASSIGN_OR_RETURN(p.joint.motion_resolution_rad, reader.GetDouble("planner.motion_resolution_rad", 0.001,
                                                                   0.2, p.joint.motion_resolution_rad));
  ASSIGN_OR_RETURN(config.options.max_planning_time_s,
                   reader.GetDouble("planner.max_planning_time_s", 0.01, 60.0, 5.0));
  ASSIGN_OR_RETURN(
      std::string fixed_rule,
      reader.GetEnum("scheduler.fixed_rule", {"by_side", "by_index_parity"}, std::string("by_side")));
  p.scheduler.fixed_rule = fixed_rule == "by_side" ? FixedRule::kBySide : FixedRule::kByIndexParity;
  return config;
}

}  // namespace exs2d::coordinator
