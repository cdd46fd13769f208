// The reach table of PlanRound on the default simulated cell (deploy/cells/sim_default.yaml): every action
// solved on every available arm, a relay leg registered for a subtask no arm does end to end, and the
// kinematics the motion is given for each.
#include "services/coordinator/motion/reach_table.h"

#include <gmock/gmock.h>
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
using ::testing::HasSubstr;

class ReachTableTest : public testing::RoundPlannerFixture {
 protected:
  std::unique_ptr<ReachTable> Table(const std::vector<robot::BoxObstacle>& boxes,
                                    const std::vector<PickPlaceAction>& actions) {
    Eigen::VectorXd start(12);
    start << planner_->park_joints(0), planner_->park_joints(1);
    std::map<std::string, const PickPlaceAction*> by_id;
    for (const PickPlaceAction& action : actions) by_id[action.subtask_id] = &action;
    absl::StatusOr<std::unique_ptr<ReachTable>> table = ReachTable::Create(
        *planning_cell_, planner_->options(), {planner_->park_joints(0), planner_->park_joints(1)}, start,
        {0, 6}, {0, 1}, boxes, by_id);
    EXPECT_TRUE(table.ok()) << table.status();
    return table.ok() ? *std::move(table) : nullptr;
  }
};

TEST_F(ReachTableTest, SolvesEveryActionOnEveryArmAndNamesWhyAnArmCannot) {
  const robot::BoxObstacle near_left = Block("near_left", 0.30, 0.30);
  const std::vector<PickPlaceAction> actions = {Action("s1", near_left, Eigen::Vector3d(0.40, 0.25, 0.05))};
  std::unique_ptr<ReachTable> table = Table({near_left}, actions);
  ASSERT_NE(table, nullptr);
  EXPECT_TRUE(table->Reaches("s1", 0));
  ASSERT_FALSE(table->Reaches("s1", 1));
  EXPECT_EQ(table->Of("s1", 1).status().code(), absl::StatusCode::kNotFound);
  absl::StatusOr<const ArmKinematics*> motion = table->ForMotion(0, actions[0]);
  ASSERT_TRUE(motion.ok()) << motion.status();
  EXPECT_EQ(*motion, &*table->Of("s1", 0));
  EXPECT_EQ(table->ForMotion(1, actions[0]).status().code(), absl::StatusCode::kNotFound);
  EXPECT_FALSE(table->HasRelay("s1"));
}

TEST_F(ReachTableTest, RegistersARelayLegOnTheGiverOnly) {
  const robot::BoxObstacle red = Block("red", 0.30, 0.42);
  const std::vector<PickPlaceAction> actions = {Action("s1", red, Eigen::Vector3d(0.30, -0.42, 0.05))};
  std::unique_ptr<ReachTable> table = Table({red}, actions);
  ASSERT_NE(table, nullptr);
  EXPECT_FALSE(table->Reaches("s1", 0));
  EXPECT_FALSE(table->Reaches("s1", 1));
  EXPECT_EQ(table->TryRelay("s1", -1, false), "");
  ASSERT_TRUE(table->HasRelay("s1"));
  EXPECT_EQ(table->RelayGiverSlot("s1"), 0);  // Left reaches the pick.
  const Eigen::Vector3d relay = table->RelayAction("s1").place_position_m;
  EXPECT_GT(relay.y(), -0.42);
  EXPECT_LT(relay.y(), 0.42);
  absl::StatusOr<const ArmKinematics*> giver = table->ForMotion(0, actions[0]);
  ASSERT_TRUE(giver.ok()) << giver.status();
  EXPECT_EQ(*giver, &table->RelayKinematics("s1"));
  EXPECT_EQ(table->ForMotion(1, actions[0]).status().code(), absl::StatusCode::kInternal);

  // With the giver ruled out at the pick, nobody can hand it over.
  std::unique_ptr<ReachTable> blocked = Table({red}, actions);
  ASSERT_NE(blocked, nullptr);
  EXPECT_THAT(blocked->TryRelay("s1", 0, true), HasSubstr("no handoff"));
  EXPECT_FALSE(blocked->HasRelay("s1"));
}

}  // namespace
}  // namespace exs2d::coordinator
