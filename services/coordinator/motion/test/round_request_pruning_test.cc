// WithoutSubtasksAndDependents on a RoundRequest: the removed subtasks and what waits on them leave the DAG,
// and so do their done ids and actions; everything else (arms, scene boxes, order) is kept as it was.
#include "services/coordinator/motion/round_request_pruning.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::Block;
using ::testing::ElementsAre;
using testing::Subtask;

std::vector<std::string> Ids(const RoundRequest& request) {
  std::vector<std::string> ids;
  for (const domain::Subtask& subtask : request.subtasks) ids.push_back(subtask.id);
  return ids;
}

std::vector<std::string> ActionIds(const RoundRequest& request) {
  std::vector<std::string> ids;
  for (const PickPlaceAction& action : request.actions) ids.push_back(action.subtask_id);
  return ids;
}

// a -> b -> c, d independent, e after d; a and d done.
RoundRequest Request() {
  RoundRequest request;
  request.subtasks = {Subtask("a"), Subtask("b", {"a"}), Subtask("c", {"b"}), Subtask("d"),
                      Subtask("e", {"d"})};
  request.done = {"a", "d"};
  const robot::BoxObstacle block = Block("block", 0.3, 0.2);
  for (const std::string id : {"b", "c", "e"}) {
    request.actions.push_back(testing::Action(id, block, Eigen::Vector3d(0.3, -0.2, 0.04)));
  }
  request.arms = {{"left", Eigen::VectorXd::Zero(6), true}, {"right", Eigen::VectorXd::Zero(6), false}};
  request.scene_boxes = {block};
  return request;
}

TEST(RoundRequestPruningTest, ARemovedSubtaskTakesItsDependentsAndTheirActionsAlong) {
  const RoundRequest rest = WithoutSubtasksAndDependents(Request(), {"b"});
  EXPECT_THAT(Ids(rest), ElementsAre("a", "d", "e"));
  EXPECT_THAT(rest.done, ElementsAre("a", "d"));
  EXPECT_THAT(ActionIds(rest), ElementsAre("e"));
  ASSERT_EQ(rest.arms.size(), 2u);
  EXPECT_FALSE(rest.arms[1].available);
  ASSERT_EQ(rest.scene_boxes.size(), 1u);
  EXPECT_EQ(rest.scene_boxes[0].name, "block");
}

TEST(RoundRequestPruningTest, ADoneIdOfARemovedSubtaskIsDropped) {
  const RoundRequest rest = WithoutSubtasksAndDependents(Request(), {"d"});
  EXPECT_THAT(Ids(rest), ElementsAre("a", "b", "c"));
  EXPECT_THAT(rest.done, ElementsAre("a"));
  EXPECT_THAT(ActionIds(rest), ElementsAre("b", "c"));
}

TEST(RoundRequestPruningTest, NothingOrUnknownIdsRemovedKeepsTheRequest) {
  for (const std::set<std::string>& removed : {std::set<std::string>{}, std::set<std::string>{"zz"}}) {
    const RoundRequest rest = WithoutSubtasksAndDependents(Request(), removed);
    EXPECT_THAT(Ids(rest), ElementsAre("a", "b", "c", "d", "e"));
    EXPECT_THAT(rest.done, ElementsAre("a", "d"));
    EXPECT_THAT(ActionIds(rest), ElementsAre("b", "c", "e"));
  }
}

TEST(RoundRequestPruningTest, ASimultaneityPartnerLeavesWithItsMember) {
  RoundRequest request = Request();
  request.subtasks[2].simultaneity_group = "g";  // c
  request.subtasks[4].simultaneity_group = "g";  // e
  const RoundRequest rest = WithoutSubtasksAndDependents(request, {"c"});
  EXPECT_THAT(Ids(rest), ElementsAre("a", "b", "d"));
  EXPECT_THAT(ActionIds(rest), ElementsAre("b"));
}

}  // namespace
}  // namespace exs2d::coordinator
