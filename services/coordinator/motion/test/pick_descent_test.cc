// Pick descents planned clear of the picked block's neighbours (issue 20, point 4a), and place descents clear
// of the placed block's (the last test). The scenes are the last
// rounds of stack-blocks-in-zone episodes outside the committed benchmark range (evaluation split, walked
// open loop with testing::NextFamilyRound), where the last block lies behind a four-block stack from the arm
// that reaches it: the IK branch found without the scene boxes swept the forearm through the stack's top
// block
// ("pick descent of right is not collision-free: right/link4 / block_red") and the whole round failed in
// every mode. PlanRound now filters the pick hover and every state of the pick descent against the scene
// boxes other than the picked one, so it chooses another branch, yaw or arm, and reports a pick no branch
// clears per subtask. Every returned trajectory is re-checked on the unpadded cell
// (RoundPlannerFixture::ExpectSafe) and, up to the grasp, against every scene box but the picked one.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::Block;
using ::testing::HasSubstr;
using testing::Subtask;

// A block of 4 cm resting at height `level` (0 = on the table) of a stack at (x, y).
robot::BoxObstacle Stacked(const std::string& name, double x, double y, int level) {
  robot::BoxObstacle box = Block(name, x, y);
  box.pose_in_world.translation().z() += 0.04 * level;
  return box;
}

// The chain s1 -> ... -> s5 of a five-block stack with s1..s4 done: only the last block remains.
RoundRequest LastBlockOfAStack(const std::vector<std::string>& stack, double stack_x, double stack_y,
                               const std::string& last, double last_x, double last_y, double pick_yaw_rad) {
  RoundRequest request;
  for (int i = 0; i < 5; ++i) {
    request.subtasks.push_back(i == 0 ? Subtask("s1")
                                      : Subtask("s" + std::to_string(i + 1), {"s" + std::to_string(i)}));
  }
  request.done = {"s1", "s2", "s3", "s4"};
  for (size_t level = 0; level < stack.size(); ++level) {
    request.scene_boxes.push_back(Stacked(stack[level], stack_x, stack_y, static_cast<int>(level)));
  }
  const robot::BoxObstacle block = Block(last, last_x, last_y);
  request.scene_boxes.push_back(block);
  request.actions = {testing::Action(
      "s5", block, Eigen::Vector3d(stack_x, stack_y, 0.04 * stack.size() + 0.04), stack.back())};
  request.actions[0].pick_yaw_rad = pick_yaw_rad;
  request.actions[0].place_yaw_rad = pick_yaw_rad;
  return request;
}

class PickDescentTest : public testing::RoundPlannerFixture {
 protected:
  // Between `from` and `to` (the events of `subtask`; `from` null: the start), no arm link touches a scene
  // box other than `object` (unpadded cell).
  void ExpectClearOfNeighbours(const RoundPlan& plan, const RoundRequest& request, const std::string& object,
                               const GripperEvent* from, const GripperEvent* to) {
    std::vector<robot::BoxObstacle> neighbours;
    for (const robot::BoxObstacle& box : request.scene_boxes) {
      if (box.name != object) neighbours.push_back(box);
    }
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
        verifying_cell_->MakeCollisionChecker(neighbours);
    ASSERT_TRUE(checker.ok()) << checker.status();
    ASSERT_NE(to, nullptr);
    for (double t = from == nullptr ? 0.0 : from->time_s; t <= to->time_s; t += 0.002) {
      absl::StatusOr<robot::CollisionReport> report = (*checker)->Check(plan.trajectory.PositionAt(t), false);
      ASSERT_TRUE(report.ok());
      ASSERT_FALSE(report->in_collision())
          << "t = " << t << ": " << report->contacts[0].body_a << " - " << report->contacts[0].body_b;
    }
  }

  // Up to the grasp of `subtask`, no arm link touches a scene box other than the picked one.
  void ExpectPickClearOfNeighbours(const RoundPlan& plan, const RoundRequest& request,
                                   const std::string& subtask, const std::string& picked) {
    ExpectClearOfNeighbours(plan, request, picked, nullptr,
                            Event(plan.trajectory, subtask, GripperAction::kGrasp));
  }

  // From the grasp to the release of `subtask`, no arm link touches a scene box other than the held one.
  void ExpectPlaceClearOfNeighbours(const RoundPlan& plan, const RoundRequest& request,
                                    const std::string& subtask, const std::string& held) {
    const GripperEvent* grasp = Event(plan.trajectory, subtask, GripperAction::kGrasp);
    ASSERT_NE(grasp, nullptr);
    ExpectClearOfNeighbours(plan, request, held, grasp,
                            Event(plan.trajectory, subtask, GripperAction::kRelease));
  }
};

// The place side (blocks-in-bowls eval seed 3160, dual paper_greedy, closed loop: "place descent of left is
// not collision-free: left/link2 / block_green_0", the round failed three times and the subtask with it):
// the place hover and every state of the place descent are filtered against the scene boxes other than the
// held object and the target, as the pick side is. Here the place lies where seed 2057's last block lay,
// 16 cm behind a four-block stack from the right base; the block comes from the free table in front.
TEST_F(PickDescentTest, APlaceBehindTheStackIsReachedClearOfTheStack) {
  RoundRequest request;
  request.subtasks = {Subtask("s1")};
  for (int level = 0; level < 4; ++level) {
    request.scene_boxes.push_back(
        Stacked(std::vector<std::string>{"block_blue", "block_green", "block_purple", "block_red"}[level],
                0.265, -0.303, level));
  }
  const robot::BoxObstacle block = Block("block_orange", 0.30, -0.10);
  request.scene_boxes.push_back(block);
  request.actions = {testing::Action("s1", block, Eigen::Vector3d(0.426, -0.336, 0.04))};
  request.actions[0].pick_yaw_rad = -0.19;
  request.actions[0].place_yaw_rad = -0.19;
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_TRUE(plan->unplannable.empty()) << plan->unplannable.front().reason;
  ASSERT_EQ(plan->round.actions.size(), 1u);
  ExpectSafe(plan->trajectory, request);
  ExpectPlaceClearOfNeighbours(*plan, request, "s1", "block_orange");
}

// stack-blocks-in-zone, eval seed 2057, last round: a four-block stack 7 cm in front of the right base, the
// last block 16 cm behind it. Before: NOT_FOUND "pick descent of right is not collision-free: right/link4 /
// block_red" (every mode).
TEST_F(PickDescentTest, LastBlockBehindTheStackIsPickedClearOfTheStack) {
  RoundRequest request = LastBlockOfAStack({"block_blue", "block_green", "block_purple", "block_red"}, 0.265,
                                           -0.303, "block_orange", 0.426, -0.336, -0.19);
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->unplannable.empty()) << plan->unplannable.front().reason;
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(plan->round.actions[0].subtask_id, "s5");
  ExpectSafe(plan->trajectory, request);
  ExpectPickClearOfNeighbours(*plan, request, "s5", "block_orange");
}

// Eval seed 2077, last round: the stack 8 cm in front of the right base, the last block beside it. Before:
// NOT_FOUND "pick descent of right is not collision-free: right/link4 / block_purple".
TEST_F(PickDescentTest, LastBlockBesideTheStackIsPickedClearOfTheStack) {
  RoundRequest request = LastBlockOfAStack({"block_white", "block_green", "block_orange", "block_purple"},
                                           0.265, -0.229, "block_red", 0.336, -0.314, 1.66);
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->unplannable.empty()) << plan->unplannable.front().reason;
  ASSERT_EQ(plan->round.actions.size(), 1u);
  ExpectSafe(plan->trajectory, request);
  ExpectPickClearOfNeighbours(*plan, request, "s5", "block_red");
}

// Eval seed 2056, last round: the last block in the left arm's far corner with the stack on the line from the
// left base to it (the forearm crosses the stack's top at every yaw and on every branch), out of the right
// arm's reach. Truly impossible top-down: reported for that subtask with its own reason, nothing moves, and
// the round is not an error.
TEST_F(PickDescentTest, APickNoBranchClearsIsReportedForItsSubtask) {
  RoundRequest request = LastBlockOfAStack({"block_purple", "block_red", "block_green", "block_orange"},
                                           0.272, 0.339, "block_blue", 0.400, 0.395, -1.75);
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  EXPECT_TRUE(plan->trajectory.times_s.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_EQ(plan->unplannable[0].subtask_id, "s5");
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("pick descent"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("block_orange"));
}

}  // namespace
}  // namespace exs2d::coordinator
