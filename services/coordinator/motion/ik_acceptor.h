// The IK filter of the round planner and the reach bound: a configuration of one arm is accepted when its own
// links are clear of each other and of the table and static obstacles, with the other arms at `start`
// (arm-arm contacts are left to the pair checks and the planner, as the other arm can move), and every tool
// tip is inside the cell's safety envelope. CreateWithObstacles adds scene boxes: the round planner's filter
// for the pick side of an action (hover and straight descent), with every scene box except the picked object,
// so an IK branch or yaw whose links would sweep through a neighbouring block is rejected while another
// branch, yaw or arm can still be chosen (the motion's dense check would otherwise only fail it afterwards).
//
// CreateWithObstacles(..., check_arm_arm = true) also keeps the arm clear of the other arms as they are in
// the `start` given to For: the round planner's second try for a single action whose motion ran into the
// parked other arm (For's start then holds the other arm at its park configuration), so another IK branch
// or yaw clear of it is chosen.
//
// Thread-safety: immutable; the functions it returns share one checker and may run concurrently.
// Status codes: Create returns the cell's MakeCollisionChecker errors.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_IK_ACCEPTOR_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_IK_ACCEPTOR_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/cell_collision_checker.h"
#include "common/robot/inverse_kinematics.h"
#include "services/coordinator/motion/path_validation.h"

namespace exs2d::coordinator {

// The colliding bodies of a rejected configuration, for error messages ("left/link3 / left/link5").
using WhyNotFn = std::function<std::string(const Eigen::VectorXd&)>;
// The first colliding body pair of a rejected configuration, for typed failures (motion_failure.h); nullopt
// when none (the tool tip outside the envelope is reported as the pair with "safety_envelope").
using ContactFn = std::function<std::optional<std::pair<std::string, std::string>>(const Eigen::VectorXd&)>;

class IkAcceptor final {
 public:
  static absl::StatusOr<IkAcceptor> Create(const cell::CellModel& cell) {
    return CreateWithObstacles(cell, {});
  }

  // Also rejects a configuration whose links touch one of `boxes` (padded as the cell pads the environment).
  static absl::StatusOr<IkAcceptor> CreateWithObstacles(const cell::CellModel& cell,
                                                        const std::vector<robot::BoxObstacle>& boxes,
                                                        bool check_arm_arm = false) {
    robot::CollisionCheckerOptions options = cell.WithSafetyEnvelope();
    options.check_arm_arm = check_arm_arm;
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
        cell.MakeCollisionChecker(boxes, {}, options);
    if (!checker.ok()) return checker.status();
    return IkAcceptor(std::shared_ptr<const robot::CellCollisionChecker>(*std::move(checker)));
  }

  // For the arm whose joints start at `offset` of the cell state `start`.
  robot::IkAcceptFn For(const Eigen::VectorXd& start, int offset) const {
    std::shared_ptr<const robot::CellCollisionChecker> checker = checker_;
    return [checker, start, offset](const Eigen::VectorXd& q) {
      Eigen::VectorXd state = start;
      state.segment(offset, q.size()) = q;
      return checker->IsCollisionFree(state.data());
    };
  }

  WhyNotFn WhyNot(const Eigen::VectorXd& start, int offset) const {
    std::shared_ptr<const robot::CellCollisionChecker> checker = checker_;
    return [checker, start, offset](const Eigen::VectorXd& q) {
      Eigen::VectorXd state = start;
      state.segment(offset, q.size()) = q;
      return FirstContacts(*checker, state, state, 1.0);
    };
  }

  ContactFn ContactOf(const Eigen::VectorXd& start, int offset) const {
    std::shared_ptr<const robot::CellCollisionChecker> checker = checker_;
    return [checker, start,
            offset](const Eigen::VectorXd& q) -> std::optional<std::pair<std::string, std::string>> {
      Eigen::VectorXd state = start;
      state.segment(offset, q.size()) = q;
      absl::StatusOr<robot::CollisionReport> report = checker->Check(state, true);
      if (!report.ok() || report->contacts.empty()) return std::nullopt;
      return std::make_pair(report->contacts[0].body_a, report->contacts[0].body_b);
    };
  }

 private:
  explicit IkAcceptor(std::shared_ptr<const robot::CellCollisionChecker> checker)
      : checker_(std::move(checker)) {}
  std::shared_ptr<const robot::CellCollisionChecker> checker_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_IK_ACCEPTOR_H_
