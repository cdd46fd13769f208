// The kinematics of one pick-and-place action on one arm, as the round planner solves it before any motion:
// the hover configurations above pick and place and the straight descents from them (ArmKinematics), under
// the IK filters of ik_acceptor.h (ArmFilters: the cell for the place side; the cell and the scene boxes
// other than the picked object for the pick side, one acceptor per picked object in PickAcceptors). A failure
// carries its typed MotionFailure (motion_failure.h: the subtask, the arm, kPickHover / kPickDescent /
// kPlaceHover / kPlaceDescent, against kUnreachable or what the blocked descent state touches).
//
// Frames and units: world frame, meters, radians; poses are the tool tip, tool pointing down, yaw about z.
// Thread-safety: SolveAction is a pure function over immutable models; a PickAcceptors is not thread-safe
// (it builds acceptors on first use); the filters it returns may be called concurrently.
// Status codes: NOT_FOUND (with the MotionFailure payload) when no yaw reaches the action; the cell's
// MakeCollisionChecker errors from PickAcceptors.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_ACTION_KINEMATICS_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_ACTION_KINEMATICS_H_

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/collision_types.h"
#include "common/robot/inverse_kinematics.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {

// One action solved for one arm: hover configurations and the straight descents from them.
struct ArmKinematics {
  Eigen::VectorXd q_prepick;
  Eigen::VectorXd q_preplace;
  std::vector<Eigen::VectorXd> pick_descent;   // q_prepick ... q_pick.
  std::vector<Eigen::VectorXd> place_descent;  // q_preplace ... q_place.
  double held_yaw_in_tool_rad = 0.0;  // The object's yaw in the tool frame (the tool may grasp turned).
  double grasp_depth_m = 0.0;  // The tool tip this far below the object's top (a parallel gripper's fingers).
};

// Names of the bodies a typed failure (motion_failure.h) is classified against: every arm of the cell and the
// round's scene boxes.
struct BodyNames {
  std::vector<std::string> arms;
  std::set<std::string> scene;
};

// The IK filters of one arm for one action (ik_acceptor.h): `accept` against the cell (its own links, the
// table, static obstacles, the envelope), `pick_accept` also against the scene boxes other than the picked
// object, for the pick hover and every state of the pick descent: the neighbours of the picked block are
// there during the descent, and a branch or yaw whose links sweep through one must lose to one that does not.
// `place_accept` is the same for the place hover and every state of the place descent, against the scene
// boxes other than the picked object (held) and the place target (released into or onto): on eval seed 3160
// of blocks-in-bowls (paper_greedy) the left arm's link2 met a neighbouring block on its place descent, and
// the dense check failed the round three times instead of another branch, yaw or arm being chosen.
struct ArmFilters {
  robot::IkAcceptFn accept;
  WhyNotFn why_not;
  robot::IkAcceptFn pick_accept;
  WhyNotFn pick_why_not;
  ContactFn contact;       // Of `accept`'s checker.
  ContactFn pick_contact;  // Of `pick_accept`'s checker.
  std::shared_ptr<const BodyNames> names;
  robot::IkAcceptFn place_accept;
  WhyNotFn place_why_not;
  ContactFn place_contact;  // Of `place_accept`'s checker.
};

BodyNames NamesOf(const cell::CellModel& cell, const std::vector<robot::BoxObstacle>& scene_boxes);

// A suction cup grips at any angle about its axis, so the tool may grasp at pick yaw + delta as long as it
// releases at place yaw + delta: the object turns by the same (place - pick) either way. Trying a few deltas
// turns wrist-limit and near-base poses that are unreachable at the nominal yaw into reachable ones, and a
// descent whose wrist would sweep a neighbouring block into one that clears it.
// A parallel gripper (the arm's end_effector) closes along tool x: only the deltas that put the fingers
// across a side of the object (held_size_m x or y) narrower than the stroke, the narrow side first, and its
// tips go grasp_depth_m (at most half the object's height) below the pick and place points; an object whose
// narrow side is not narrower than the stroke is NOT_FOUND, typed unreachable at the grasp.
absl::StatusOr<ArmKinematics> SolveAction(const cell::CellArm& arm, const PickPlaceAction& action,
                                          const Eigen::VectorXd& seed, const ArmFilters& filters,
                                          const RoundPlannerOptions& options);

// The pick-side IK filters (ArmFilters::pick_accept) per picked object: one acceptor per distinct
// pick_object_id over the scene boxes without that object, built on first use. An action without an object
// id leaves out the boxes under its pick instead (one acceptor per such subtask).
class PickAcceptors {
 public:
  PickAcceptors(const cell::CellModel& cell, const std::vector<robot::BoxObstacle>& scene_boxes,
                const IkAcceptor& cell_only)
      : cell_(cell),
        scene_boxes_(scene_boxes),
        cell_only_(cell_only),
        names_(std::make_shared<const BodyNames>(NamesOf(cell, scene_boxes))) {}

  // The filters of the arm whose joints start at `offset` of `start`, for `action`.
  absl::StatusOr<ArmFilters> For(const PickPlaceAction& action, const Eigen::VectorXd& start, int offset) {
    const std::string pick_key = PickKey(action);
    auto pick = by_object_.find(pick_key);
    if (pick == by_object_.end()) {
      absl::StatusOr<IkAcceptor> acceptor =
          IkAcceptor::CreateWithObstacles(cell_, SceneBoxesWithout(action, false));
      if (!acceptor.ok()) return acceptor.status();
      pick = by_object_.emplace(pick_key, *std::move(acceptor)).first;
    }
    const std::string place_key = PlaceKey(action);
    auto place = by_place_.find(place_key);
    if (place == by_place_.end()) {
      absl::StatusOr<IkAcceptor> acceptor =
          IkAcceptor::CreateWithObstacles(cell_, SceneBoxesWithout(action, true));
      if (!acceptor.ok()) return acceptor.status();
      place = by_place_.emplace(place_key, *std::move(acceptor)).first;
    }
    return FiltersOf(cell_only_, pick->second, place->second, start, offset);
  }

  // The same filters, also clear of the other arms as they are in `start` (IkAcceptor's check_arm_arm):
  // for a single action whose motion ran into the parked other arm.
  absl::StatusOr<ArmFilters> ClearOfOtherArms(const PickPlaceAction& action, const Eigen::VectorXd& start,
                                              int offset) {
    absl::StatusOr<IkAcceptor> cell_only = IkAcceptor::CreateWithObstacles(cell_, {}, true);
    if (!cell_only.ok()) return cell_only.status();
    absl::StatusOr<IkAcceptor> pick_side =
        IkAcceptor::CreateWithObstacles(cell_, SceneBoxesWithout(action, false), true);
    if (!pick_side.ok()) return pick_side.status();
    absl::StatusOr<IkAcceptor> place_side =
        IkAcceptor::CreateWithObstacles(cell_, SceneBoxesWithout(action, true), true);
    if (!place_side.ok()) return place_side.status();
    return FiltersOf(*cell_only, *pick_side, *place_side, start, offset);
  }

 private:
  // An arm's filters from the three acceptors: the cell alone, the pick side's scene, the place side's.
  ArmFilters FiltersOf(const IkAcceptor& cell_only, const IkAcceptor& pick_side, const IkAcceptor& place_side,
                       const Eigen::VectorXd& start, int offset) const {
    ArmFilters filters;
    filters.accept = cell_only.For(start, offset);
    filters.why_not = cell_only.WhyNot(start, offset);
    filters.contact = cell_only.ContactOf(start, offset);
    filters.pick_accept = pick_side.For(start, offset);
    filters.pick_why_not = pick_side.WhyNot(start, offset);
    filters.pick_contact = pick_side.ContactOf(start, offset);
    filters.place_accept = place_side.For(start, offset);
    filters.place_why_not = place_side.WhyNot(start, offset);
    filters.place_contact = place_side.ContactOf(start, offset);
    filters.names = names_;
    return filters;
  }

  // One acceptor per picked object; an action without an object id gets its own.
  static std::string PickKey(const PickPlaceAction& action) {
    return action.pick_object_id.empty() ? absl::StrCat("\n", action.subtask_id) : action.pick_object_id;
  }
  // One per (picked object, place target); an unnamed one of either makes it the action's own.
  static std::string PlaceKey(const PickPlaceAction& action) {
    return action.pick_object_id.empty() || action.place_target_id.empty()
               ? absl::StrCat("\n", action.subtask_id)
               : absl::StrCat(action.pick_object_id, "\n", action.place_target_id);
  }
  // The scene boxes without the picked object and, with `without_target`, the place target: by name, or for
  // an unnamed one the boxes under its pick (place) point.
  std::vector<robot::BoxObstacle> SceneBoxesWithout(const PickPlaceAction& action,
                                                    bool without_target) const {
    std::vector<robot::BoxObstacle> others;
    for (const robot::BoxObstacle& box : scene_boxes_) {
      const bool picked = action.pick_object_id.empty() ? robot::CoversXy(box, action.pick_position_m)
                                                        : box.name == action.pick_object_id;
      const bool target =
          without_target && (action.place_target_id.empty() ? robot::CoversXy(box, action.place_position_m)
                                                            : box.name == action.place_target_id);
      if (!picked && !target) others.push_back(box);
    }
    return others;
  }

  const cell::CellModel& cell_;
  const std::vector<robot::BoxObstacle>& scene_boxes_;
  const IkAcceptor& cell_only_;
  std::shared_ptr<const BodyNames> names_;
  std::map<std::string, IkAcceptor> by_object_;
  std::map<std::string, IkAcceptor> by_place_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_ACTION_KINEMATICS_H_
