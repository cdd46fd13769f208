#include "services/coordinator/motion/relay_leg.h"

#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/relay_point.h"

namespace exs2d::coordinator {

absl::StatusOr<RelayLeg> PlanRelayLeg(const cell::CellModel& cell, const RoundPlannerOptions& options,
                                      const std::vector<int>& available_arms, const Eigen::VectorXd& start,
                                      const std::vector<int>& offsets, const IkAcceptor& acceptor,
                                      PickAcceptors& pick_acceptors,
                                      const std::vector<robot::BoxObstacle>& scene_boxes,
                                      const PickPlaceAction& action,
                                      const std::vector<const PickPlaceAction*>& others, int blocked_slot,
                                      bool blocked_pick) {
  if (available_arms.size() != 2) return absl::FailedPreconditionError("no handoff: one arm only");
  std::vector<bool> pick_reach;
  std::vector<bool> place_reach;
  for (size_t slot = 0; slot < available_arms.size(); ++slot) {
    const int k = available_arms[slot];
    const cell::CellArm& arm = cell.arms()[k];
    const Eigen::VectorXd seed = start.segment(offsets[k], arm.robot->dof());
    pick_reach.push_back(ReachesTopDown(arm, action.pick_position_m, action.pick_yaw_rad,
                                        options.approach_height_m, seed, acceptor.For(start, offsets[k]),
                                        options.cartesian));
    place_reach.push_back(ReachesTopDown(arm, action.place_position_m, action.place_yaw_rad,
                                         options.approach_height_m, seed, acceptor.For(start, offsets[k]),
                                         options.cartesian));
    if (static_cast<int>(slot) == blocked_slot) (blocked_pick ? pick_reach : place_reach).back() = false;
  }
  int giver = -1;
  for (int slot = 0; slot < 2 && giver < 0; ++slot) {
    if (pick_reach[slot] && place_reach[1 - slot]) giver = slot;
  }
  if (giver < 0) {
    return absl::NotFoundError(
        "no handoff either: no arm reaches the pick while the other reaches the place");
  }
  RelayPointRequest relay;
  relay.pick_position_m = action.pick_position_m;
  relay.pick_yaw_rad = action.pick_yaw_rad;
  relay.place_position_m = action.place_position_m;
  relay.held_size_m = action.held_size_m;
  relay.pick_object_id = action.pick_object_id;
  relay.obstacles = scene_boxes;
  // Keep the spots other actions release at free too: one of them may run in this round.
  for (const PickPlaceAction* other : others) {
    robot::BoxObstacle spot;
    spot.name = absl::StrCat("place:", other->subtask_id);
    spot.pose_in_world = robot::MakePoseXyzYaw(
        other->place_position_m - Eigen::Vector3d(0, 0, 0.5 * other->held_size_m.z()), other->place_yaw_rad);
    spot.size_m = other->held_size_m;
    relay.obstacles.push_back(spot);
  }
  relay.giver_arm = available_arms[giver];
  relay.taker_arm = available_arms[1 - giver];
  for (size_t k = 0; k < cell.arms().size(); ++k) {
    relay.seeds.push_back(start.segment(offsets[k], cell.arms()[k].robot->dof()));
    relay.accept.push_back(acceptor.For(start, offsets[k]));
  }
  RelayPointOptions relay_options = options.relay;
  relay_options.approach_height_m = options.approach_height_m;
  relay_options.cartesian = options.cartesian;
  PickPlaceAction to_relay = action;
  to_relay.place_target_id.clear();
  std::optional<ArmKinematics> leg;
  const int k = relay.giver_arm;
  absl::StatusOr<ArmFilters> giver_filters = pick_acceptors.For(to_relay, start, offsets[k]);
  if (!giver_filters.ok()) return giver_filters.status();
  auto verify = [&](const RelayPoint& point) {
    to_relay.place_position_m = point.release_position_m;
    to_relay.place_yaw_rad = point.yaw_rad;
    absl::StatusOr<ArmKinematics> solved =
        SolveAction(cell.arms()[k], to_relay, relay.seeds[k], *giver_filters, options);
    if (!solved.ok()) return false;
    leg = *std::move(solved);
    return true;
  };
  absl::StatusOr<RelayPoint> point = FindRelayPoint(cell, relay, relay_options, verify);
  if (!point.ok()) return point.status();
  return RelayLeg{to_relay, *std::move(leg), giver};
}

}  // namespace exs2d::coordinator
