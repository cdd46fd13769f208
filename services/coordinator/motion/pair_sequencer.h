// The pair sequencer of PlanRound (round_planner.h): the scheduler's pair feasibility (SchedulingProblem::
// pair_feasible) on the arm-arm model, and the order of events each accepted pair runs in. For two actions
// on the two arms it checks the configurations the arms hold at the same time: picks side by side, or one
// after the other (ScheduledAction::picks_second); places together, or the follower's place waiting for the
// leader's release (pipelined, or staggered when the places are closer than stagger_distance_m or collide),
// the follower holding at its pick hover or, when that is in the way, at its park (waits_at_park). A
// simultaneity group's pair must be clear at every phase boundary (hover, grasp, transport, release) and is
// never sequenced; its refusal is recorded as a typed GroupMotionFailure.
//
// The candidate loop rejects pairs whose motion failed (Reject) and, past max_motion_candidates, stops every
// pair but a group's (ForceSingle); Feasible answers for the current state, so each scheduling call sees it.
//
// Frames and units: joint configurations in rad, places in the world frame (m). Thread-safety: not
// thread-safe (Feasible records what it accepted); one sequencer per PlanRound call.
// Status codes: Create returns the cell's MakeCollisionChecker errors.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_PAIR_SEQUENCER_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_PAIR_SEQUENCER_H_

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/cell_collision_checker.h"
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/reach_table.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

// How a pair the pre-check accepted runs; empty: picks and places side by side.
struct PairSequence {
  std::string waiting;  // Subtask whose place waits for the other's release (pipelined or staggered).
  bool waits_at_park = false;
  std::string picks_second;  // Subtask whose pick waits for the other's.
};

class PairSequencer final {
 public:
  // `reach` must outlive the sequencer. `group_of`: simultaneity group by subtask id; `look_ahead_only`:
  // subtasks the scheduler counts but that are never paired this round (not grounded, or no arm does them
  // from here).
  static absl::StatusOr<std::unique_ptr<PairSequencer>> Create(const cell::CellModel& cell,
                                                               const ReachTable& reach,
                                                               std::vector<Eigen::VectorXd> park,
                                                               double stagger_distance_m,
                                                               std::map<std::string, std::string> group_of,
                                                               std::set<std::string> look_ahead_only);

  // SchedulingProblem::pair_feasible: true when the pair can run in some order of events (recorded for
  // Sequence).
  bool Feasible(const PairAssignment& pair);
  // Sets staggered / waits_at_park / picks_second on a two-action round from its accepted order.
  void Sequence(ScheduledRound* round) const;
  // The pair (both orders) is refused from now on.
  void Reject(const ScheduledAction& a, const ScheduledAction& b);
  // Every pair but a simultaneity group's is refused from now on.
  void ForceSingle() { force_single_ = true; }
  bool SameGroup(const std::string& a, const std::string& b) const;

  // Why the best (least-failing) of a group's refused assignments was refused: an assignment whose motion
  // failed got further than one the kinematic pre-check refused, and within each kind a later phase
  // (GroupMotionFailure's order: hover, descend, ..., park) further than an earlier one; of equals, the
  // first refused (the scheduler's preferred). Every refusal goes through RecordGroupFailure.
  const std::optional<GroupMotionFailure>& group_failure() const { return group_failure_; }
  void RecordGroupFailure(GroupMotionFailure failure, bool from_motion = true);

 private:
  PairSequencer(const cell::CellModel& cell, const ReachTable& reach) : cell_(cell), reach_(reach) {}

  // One side of a pair: its cell arm, kinematics and subtask.
  struct Side {
    int arm = 0;
    const ArmKinematics* kinematics = nullptr;
    const std::string* subtask_id = nullptr;
  };
  // The cell state with the two sides' arms at the given configurations, the others at the start.
  Eigen::VectorXd With(const Side& a, const Eigen::VectorXd& q_a, const Side& b,
                       const Eigen::VectorXd& q_b) const;
  bool Clear(const Side& a, const Eigen::VectorXd& q_a, const Side& b, const Eigen::VectorXd& q_b) const;
  // A group's pair: clear at every phase boundary, else the typed failure recorded.
  bool GroupFeasible(const PairAssignment& pair, const Side& first, const Side& second);
  // The order with `lead` placing first, or nullopt when the arms collide in it.
  std::optional<PairSequence> Order(const Side& lead, const Side& follow, bool picks_together, bool close,
                                    bool pipelined) const;

  const cell::CellModel& cell_;
  const ReachTable& reach_;
  std::vector<Eigen::VectorXd> park_;
  double stagger_distance_m_ = 0.0;
  std::map<std::string, std::string> group_of_;
  std::set<std::string> look_ahead_only_;
  std::unique_ptr<robot::CellCollisionChecker> checker_;  // Arms and the cell only, with the envelope.
  std::map<std::string, PairSequence> sequence_of_;       // By "a@arm+b@arm".
  std::set<std::string> rejected_;
  bool force_single_ = false;
  std::optional<GroupMotionFailure> group_failure_;
  int group_failure_rank_ = -1;  // Of group_failure_ (RecordGroupFailure's order).
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_PAIR_SEQUENCER_H_
