// The pair sequencer of PlanRound on the default simulated cell (deploy/cells/sim_default.yaml): which pairs
// the arm-arm pre-check accepts, the order of events it records for them, and the refusals the candidate
// loop adds.
#include "services/coordinator/motion/pair_sequencer.h"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::Action;
using testing::Block;

class PairSequencerTest : public testing::RoundPlannerFixture {
 protected:
  // The reach table and a sequencer for `actions` (s1 on left, s2 on right), both arms parked.
  void Build(const std::vector<robot::BoxObstacle>& boxes, std::vector<PickPlaceAction> actions,
             std::map<std::string, std::string> group_of = {}) {
    actions_ = std::move(actions);
    Eigen::VectorXd start(12);
    start << planner_->park_joints(0), planner_->park_joints(1);
    std::map<std::string, const PickPlaceAction*> by_id;
    for (const PickPlaceAction& action : actions_) by_id[action.subtask_id] = &action;
    const std::vector<Eigen::VectorXd> park = {planner_->park_joints(0), planner_->park_joints(1)};
    absl::StatusOr<std::unique_ptr<ReachTable>> reach =
        ReachTable::Create(*planning_cell_, planner_->options(), park, start, {0, 6}, {0, 1}, boxes, by_id);
    ASSERT_TRUE(reach.ok()) << reach.status();
    reach_ = *std::move(reach);
    ASSERT_TRUE(reach_->Reaches("s1", 0));
    ASSERT_TRUE(reach_->Reaches("s2", 1));
    absl::StatusOr<std::unique_ptr<PairSequencer>> sequencer = PairSequencer::Create(
        *planning_cell_, *reach_, park, planner_->options().stagger_distance_m, std::move(group_of), {});
    ASSERT_TRUE(sequencer.ok()) << sequencer.status();
    sequencer_ = *std::move(sequencer);
  }

  static PairAssignment Pair() {
    PairAssignment pair;
    pair.first = {"s1", "left", ActionLeg::kWhole};
    pair.second = {"s2", "right", ActionLeg::kWhole};
    return pair;
  }
  static ScheduledRound Round() {
    ScheduledRound round;
    round.actions.resize(2);
    round.actions[0].subtask_id = "s1";
    round.actions[0].arm = "left";
    round.actions[1].subtask_id = "s2";
    round.actions[1].arm = "right";
    return round;
  }

  std::vector<PickPlaceAction> actions_;
  std::unique_ptr<ReachTable> reach_;
  std::unique_ptr<PairSequencer> sequencer_;
};

TEST_F(PairSequencerTest, FarApartPairRunsSideBySide) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  Build({red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
                      Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))});
  EXPECT_TRUE(sequencer_->Feasible(Pair()));
  ScheduledRound round = Round();
  sequencer_->Sequence(&round);
  for (const ScheduledAction& action : round.actions) {
    EXPECT_FALSE(action.staggered) << action.subtask_id;
    EXPECT_FALSE(action.waits_at_park) << action.subtask_id;
    EXPECT_FALSE(action.picks_second) << action.subtask_id;
  }
}

TEST_F(PairSequencerTest, ClosePlacesAreStaggered) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  // 6 cm apart, closer than stagger_distance_m (10 cm): one arm places, parks, then the other.
  Build({red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.03, 0.05)),
                      Action("s2", blue, Eigen::Vector3d(0.40, -0.03, 0.05))});
  ASSERT_TRUE(sequencer_->Feasible(Pair()));
  ScheduledRound round = Round();
  sequencer_->Sequence(&round);
  EXPECT_NE(round.actions[0].staggered, round.actions[1].staggered);  // Exactly one waits.
  EXPECT_FALSE(round.actions[0].picks_second || round.actions[1].picks_second);
}

TEST_F(PairSequencerTest, RejectedAndForcedSinglePairsAreRefused) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  Build({red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
                      Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))});
  ScheduledRound round = Round();
  sequencer_->Reject(round.actions[1], round.actions[0]);
  EXPECT_FALSE(sequencer_->Feasible(Pair()));  // Both orders refused.

  Build({red, blue}, {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
                      Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))});
  sequencer_->ForceSingle();
  EXPECT_FALSE(sequencer_->Feasible(Pair()));
}

TEST_F(PairSequencerTest, AGroupIsExemptFromForceSingleButNotFromTheArmArmCheck) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  Build({red, blue},
        {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
         Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))},
        {{"s1", "g"}, {"s2", "g"}});
  EXPECT_TRUE(sequencer_->SameGroup("s1", "s2"));
  sequencer_->ForceSingle();
  EXPECT_TRUE(sequencer_->Feasible(Pair()));
  EXPECT_FALSE(sequencer_->group_failure().has_value());

  // Both releasing at one spot: the arms collide at the release, a typed failure of the group.
  Build({red, blue},
        {Action("s1", red, Eigen::Vector3d(0.42, 0.0, 0.05)),
         Action("s2", blue, Eigen::Vector3d(0.42, 0.0, 0.05))},
        {{"s1", "g"}, {"s2", "g"}});
  EXPECT_FALSE(sequencer_->Feasible(Pair()));
  ASSERT_TRUE(sequencer_->group_failure().has_value());
  EXPECT_EQ(sequencer_->group_failure()->group, "g");
  EXPECT_EQ(sequencer_->group_failure()->assignment, (std::vector<std::string>{"s1@left", "s2@right"}));
}

// The group's reason is its best assignment's: a motion failure beats a pre-check refusal, a later phase an
// earlier one, and an equal or worse failure recorded later does not overwrite it (before, the last one
// tried won: carry-tray-to-stand reported its crossed assignment's "lift" instead of the straight one's).
TEST_F(PairSequencerTest, TheGroupFailureIsTheLeastFailingAssignments) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  Build({red, blue},
        {Action("s1", red, Eigen::Vector3d(0.42, 0.0, 0.05)),
         Action("s2", blue, Eigen::Vector3d(0.42, 0.0, 0.05))},
        {{"s1", "g"}, {"s2", "g"}});
  ASSERT_FALSE(sequencer_->Feasible(Pair()));  // Pre-check: the arms collide over the one release spot.
  ASSERT_TRUE(sequencer_->group_failure().has_value());
  EXPECT_EQ(sequencer_->group_failure()->phase, "transport");

  auto failure = [](const std::string& phase, const std::string& against) {
    GroupMotionFailure f;
    f.group = "g";
    f.phase = phase;
    f.against = against;
    return f;
  };
  sequencer_->RecordGroupFailure(failure("lift", "right/held:tray"));  // A motion got further.
  EXPECT_EQ(sequencer_->group_failure()->against, "right/held:tray");
  sequencer_->RecordGroupFailure(failure("descend", "post"));            // Earlier phase: kept out.
  sequencer_->RecordGroupFailure(failure("lift", "left/link6"));         // Equal: the first stays.
  sequencer_->RecordGroupFailure(failure("park", "left/link3"), false);  // A pre-check: below any motion.
  EXPECT_EQ(sequencer_->group_failure()->phase, "lift");
  EXPECT_EQ(sequencer_->group_failure()->against, "right/held:tray");
  sequencer_->RecordGroupFailure(failure("descend_to_place", "stand"));
  EXPECT_EQ(sequencer_->group_failure()->phase, "descend_to_place");
  EXPECT_EQ(sequencer_->group_failure()->against, "stand");
}

}  // namespace
}  // namespace exs2d::coordinator
