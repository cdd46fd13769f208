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
struct ArmFilters {
  robot::IkAcceptFn accept;
  WhyNotFn why_not;
  robot::IkAcceptFn pick_accept;
  WhyNotFn pick_why_not;
  ContactFn contact;       // Of `accept`'s checker.
  ContactFn pick_contact;  // Of `pick_accept`'s checker.
  std::shared_ptr<const BodyNames> names;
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
    const bool named = !action.pick_object_id.empty();
    const std::string key = named ? action.pick_object_id : absl::StrCat("\n", action.subtask_id);
    auto it = by_object_.find(key);
    if (it == by_object_.end()) {
      std::vector<robot::BoxObstacle> others;
      for (const robot::BoxObstacle& box : scene_boxes_) {
        const bool picked =
            named ? box.name == action.pick_object_id : robot::CoversXy(box, action.pick_position_m);
        if (!picked) others.push_back(box);
      }
      absl::StatusOr<IkAcceptor> acceptor = IkAcceptor::CreateWithObstacles(cell_, others);
      if (!acceptor.ok()) return acceptor.status();
      it = by_object_.emplace(key, *std::move(acceptor)).first;
    }
    return ArmFilters{cell_only_.For(start, offset),
                      cell_only_.WhyNot(start, offset),
                      it->second.For(start, offset),
                      it->second.WhyNot(start, offset),
                      cell_only_.ContactOf(start, offset),
                      it->second.ContactOf(start, offset),
                      names_};
  }

  // The same filters, also clear of the other arms as they are in `start` (IkAcceptor's check_arm_arm):
  // for a single action whose motion ran into the parked other arm.
  absl::StatusOr<ArmFilters> ClearOfOtherArms(const PickPlaceAction& action, const Eigen::VectorXd& start,
                                              int offset) {
    std::vector<robot::BoxObstacle> others;
    for (const robot::BoxObstacle& box : scene_boxes_) {
      const bool picked = action.pick_object_id.empty() ? robot::CoversXy(box, action.pick_position_m)
                                                        : box.name == action.pick_object_id;
      if (!picked) others.push_back(box);
    }
    absl::StatusOr<IkAcceptor> cell_only = IkAcceptor::CreateWithObstacles(cell_, {}, true);
    if (!cell_only.ok()) return cell_only.status();
    absl::StatusOr<IkAcceptor> pick_side = IkAcceptor::CreateWithObstacles(cell_, others, true);
    if (!pick_side.ok()) return pick_side.status();
    return ArmFilters{cell_only->For(start, offset),
                      cell_only->WhyNot(start, offset),
                      pick_side->For(start, offset),
                      pick_side->WhyNot(start, offset),
                      cell_only->ContactOf(start, offset),
                      pick_side->ContactOf(start, offset),
                      names_};
  }

 private:
  const cell::CellModel& cell_;
  const std::vector<robot::BoxObstacle>& scene_boxes_;
  const IkAcceptor& cell_only_;
  std::shared_ptr<const BodyNames> names_;
  std::map<std::string, IkAcceptor> by_object_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_ACTION_KINEMATICS_H_
