// RoundRequestFromProto: the one path from a PlanRound message to the round planner's request.
#include "services/coordinator/coordination_conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/motion_failure.h"

namespace exs2d::coordinator {
namespace {

namespace cv1 = ::exs2d::coordination::v1;
namespace common = ::exs2d::common::v1;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

common::SceneObject Object(const std::string& id, common::ObjectCategory category, double x, double y) {
  common::SceneObject object;
  object.set_id(id);
  object.set_category(category);
  object.mutable_pose()->set_frame("world");
  object.mutable_pose()->set_x_m(x);
  object.mutable_pose()->set_y_m(y);
  object.set_top_height_m(category == common::OBJECT_CATEGORY_ZONE ? 0.001 : 0.04);
  object.mutable_size_m()->set_x(category == common::OBJECT_CATEGORY_ZONE ? 0.12 : 0.04);
  object.mutable_size_m()->set_y(category == common::OBJECT_CATEGORY_ZONE ? 0.12 : 0.04);
  object.mutable_size_m()->set_z(category == common::OBJECT_CATEGORY_ZONE ? 0.001 : 0.04);
  return object;
}

common::Pose TopDown(double x, double y, double z) {
  common::Pose pose;
  pose.set_frame("world");
  pose.mutable_position_m()->set_x(x);
  pose.mutable_position_m()->set_y(y);
  pose.mutable_position_m()->set_z(z);
  pose.mutable_orientation()->set_x(1.0);  // Tool z down: a half turn about x.
  return pose;
}

// A stack: s1 puts block_red on the green zone, s2 puts block_blue on block_red.
cv1::PlanRoundRequest StackRequest() {
  cv1::PlanRoundRequest request;
  common::Subtask* s1 = request.mutable_dag()->add_subtasks();
  s1->set_id("s1");
  common::Subtask* s2 = request.mutable_dag()->add_subtasks();
  s2->set_id("s2");
  s2->add_predecessors("s1");
  *request.add_scene_objects() = Object("block_red", common::OBJECT_CATEGORY_BLOCK, 0.3, 0.2);
  *request.add_scene_objects() = Object("zone_green", common::OBJECT_CATEGORY_ZONE, 0.3, -0.2);
  *request.add_scene_objects() = Object("block_blue", common::OBJECT_CATEGORY_BLOCK, 0.4, 0.1);
  cv1::ActionWithObjects* g1 = request.add_grounded_actions();
  g1->set_pick_object_id("block_red");
  g1->set_place_object_id("zone_green");
  common::GroundedAction* a1 = g1->mutable_action();
  a1->set_subtask_id("s1");
  *a1->mutable_pick_pose() = TopDown(0.3, 0.2, 0.04);
  *a1->mutable_place_pose() = TopDown(0.3, -0.2, 0.041);
  a1->set_object_height_m(0.04);
  cv1::ActionWithObjects* g2 = request.add_grounded_actions();
  g2->set_pick_object_id("block_blue");
  g2->set_place_object_id("block_red");
  common::GroundedAction* a2 = g2->mutable_action();
  a2->set_subtask_id("s2");
  *a2->mutable_pick_pose() = TopDown(0.4, 0.1, 0.04);
  *a2->mutable_place_pose() = TopDown(0.3, 0.2, 0.08);  // On block_red where it stands now.
  a2->set_object_height_m(0.04);
  return request;
}

TEST(CoordinationConversionsTest, ObstaclesComeFromTheSceneWithoutFlatMarkingsPlusExtraBoxes) {
  cv1::PlanRoundRequest request = StackRequest();
  common::Box* extra = request.add_obstacles();
  extra->set_id("post");
  extra->mutable_pose()->set_frame("world");
  extra->mutable_pose()->mutable_orientation()->set_w(1.0);
  extra->mutable_size_m()->set_x(0.05);
  extra->mutable_size_m()->set_y(0.05);
  extra->mutable_size_m()->set_z(0.3);
  absl::StatusOr<RoundRequest> converted = RoundRequestFromProto(request);
  ASSERT_TRUE(converted.ok()) << converted.status();
  std::vector<std::string> names;
  for (const robot::BoxObstacle& box : converted->scene_boxes) names.push_back(box.name);
  EXPECT_THAT(names, ElementsAre("block_red", "block_blue", "post"));
}

TEST(CoordinationConversionsTest, GroundedIdsAreKeptAndAPipelinedPlaceIsPredicted) {
  absl::StatusOr<RoundRequest> converted = RoundRequestFromProto(StackRequest());
  ASSERT_TRUE(converted.ok()) << converted.status();
  ASSERT_EQ(converted->actions.size(), 2u);
  EXPECT_EQ(converted->actions[0].pick_object_id, "block_red");
  EXPECT_EQ(converted->actions[0].place_target_id, "zone_green");
  const PickPlaceAction& second = converted->actions[1];
  EXPECT_EQ(second.pick_object_id, "block_blue");
  EXPECT_EQ(second.place_target_id, "block_red");
  // On block_red's release point, one block higher, not where block_red stands now.
  EXPECT_NEAR(second.place_position_m.x(), 0.3, 1e-9);
  EXPECT_NEAR(second.place_position_m.y(), -0.2, 1e-9);
  EXPECT_NEAR(second.place_position_m.z(), 0.081, 1e-9);
}

TEST(CoordinationConversionsTest, AnIdThatNamesNoSceneObjectIsInvalidNamingTheField) {
  cv1::PlanRoundRequest request = StackRequest();
  request.mutable_grounded_actions(1)->set_place_object_id("block_pink");
  absl::StatusOr<RoundRequest> converted = RoundRequestFromProto(request);
  EXPECT_TRUE(absl::IsInvalidArgument(converted.status()));
  EXPECT_THAT(std::string(converted.status().message()), HasSubstr("grounded_actions[1].place_object_id"));
}

TEST(CoordinationConversionsTest, TwoActionsForOneSubtaskAreInvalid) {
  cv1::PlanRoundRequest request = StackRequest();
  *request.add_actions() = request.grounded_actions(0).action();
  absl::StatusOr<RoundRequest> converted = RoundRequestFromProto(request);
  EXPECT_TRUE(absl::IsInvalidArgument(converted.status()));
  EXPECT_THAT(std::string(converted.status().message()), HasSubstr("grounded_actions[0].action.subtask_id"));
}

TEST(CoordinationConversionsTest, AnUnknownFailedSubtaskIsInvalid) {
  cv1::PlanRoundRequest request = StackRequest();
  request.add_failed_subtask_ids("s9");
  absl::StatusOr<RoundRequest> converted = RoundRequestFromProto(request);
  EXPECT_TRUE(absl::IsInvalidArgument(converted.status()));
  EXPECT_THAT(std::string(converted.status().message()), HasSubstr("failed_subtask_ids"));
}

TEST(RoundRequestFromProtoTest, FailedAndDeferredSubtasksLeaveTheRoundWithWhatWaitsOnThem) {
  // s3 is independent of the stack s1 -> s2.
  cv1::PlanRoundRequest request = StackRequest();
  request.mutable_dag()->add_subtasks()->set_id("s3");
  cv1::PlanRoundRequest failed = request;
  failed.clear_grounded_actions();
  failed.add_failed_subtask_ids("s1");
  absl::StatusOr<RoundRequest> round = RoundRequestFromProto(failed);
  ASSERT_TRUE(round.ok()) << round.status();
  ASSERT_EQ(round->subtasks.size(), 1u);  // s2 waits on the failed s1: not part of the round either.
  EXPECT_EQ(round->subtasks[0].id, "s3");

  cv1::PlanRoundRequest deferred = request;
  deferred.add_deferred_subtask_ids("s3");
  round = RoundRequestFromProto(deferred);
  ASSERT_TRUE(round.ok()) << round.status();
  ASSERT_EQ(round->subtasks.size(), 2u);
  EXPECT_EQ(round->subtasks[0].id, "s1");
  EXPECT_EQ(round->subtasks[1].id, "s2");

  // Only a ready subtask can sit a round out.
  cv1::PlanRoundRequest not_ready = request;
  not_ready.add_deferred_subtask_ids("s2");
  round = RoundRequestFromProto(not_ready);
  EXPECT_EQ(round.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(round.status().message(), HasSubstr("deferred_subtask_ids[0]"));
}

// A failed PlanRound names the subtasks its typed failure belongs to (PlanRoundFailure, sent to the caller in
// the trailing metadata), so the orchestrator charges those only; a failure without one names none.
// bench-200 seeds 3145 and 3146: a planning budget that ran out under load came back as DEADLINE_EXCEEDED,
// which the orchestrator took for a coordinator that did not answer; it retried it as an outage and failed
// the task. It is ABORTED (a planning failure of this round) whenever the call still had time, and keeps the
// typed failure that names its subtask.
TEST(PlanRoundFailureTest, APlanningBudgetThatRanOutIsAbortedNotTheCallsDeadline) {
  GroupMotionFailure group{"fold", {"g1@left", "g2@right"}, "hover", "left", "right/link6", ""};
  absl::Status timed_out(absl::StatusCode::kDeadlineExceeded,
                         "rrt_connect found no collision-free path within 0.5 s");
  for (const absl::Status& base : {timed_out, GroupMotionError(group)}) {
    absl::Status planning = base;
    if (!absl::IsDeadlineExceeded(planning)) {
      planning = absl::Status(absl::StatusCode::kDeadlineExceeded, base.message());
      base.ForEachPayload([&](absl::string_view url, const absl::Cord& p) { planning.SetPayload(url, p); });
    }
    const absl::Status answered = PlanRoundStatusForCaller(planning, absl::Seconds(3), 0.5);
    EXPECT_EQ(answered.code(), absl::StatusCode::kAborted);
    EXPECT_THAT(std::string(answered.message()), ::testing::StartsWith("planning budget of 0.5 s ran out: "));
    EXPECT_EQ(PlanRoundFailureFromStatus(answered).has_value(),
              PlanRoundFailureFromStatus(planning).has_value());
  }
  // The call's own deadline passed: DEADLINE_EXCEEDED as it is. Other codes are never changed.
  EXPECT_EQ(PlanRoundStatusForCaller(timed_out, absl::ZeroDuration(), 0.5).code(),
            absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(PlanRoundStatusForCaller(absl::NotFoundError("x"), absl::Seconds(3), 0.5).code(),
            absl::StatusCode::kNotFound);
}

TEST(PlanRoundFailureTest, NamesTheSubtasksOfATypedFailure) {
  GroupMotionFailure group{"fold", {"g1@left", "g2@right"}, "hover", "left", "right/link6", ""};
  std::optional<cv1::PlanRoundFailure> failure = PlanRoundFailureFromStatus(GroupMotionError(group));
  ASSERT_TRUE(failure.has_value());
  ASSERT_EQ(failure->subtasks_size(), 2);
  EXPECT_EQ(failure->subtasks(0).subtask_id(), "g1");
  EXPECT_EQ(failure->subtasks(1).subtask_id(), "g2");
  EXPECT_THAT(failure->subtasks(0).reason(), HasSubstr("cannot run together"));
  EXPECT_FALSE(failure->lasting()) << "a motion failure may clear on the next observation";
  group.lasting = true;
  failure = PlanRoundFailureFromStatus(GroupMotionError(group));
  ASSERT_TRUE(failure.has_value());
  EXPECT_TRUE(failure->lasting());

  MotionFailure motion;
  motion.subtask_id = "s3";
  motion.arm = "left";
  motion.phase = ActionPhase::kPlaceHover;
  motion.against = Obstruction::kOtherArm;
  failure = PlanRoundFailureFromStatus(WithMotionFailure(absl::DeadlineExceededError("out of time"), motion));
  ASSERT_TRUE(failure.has_value());
  ASSERT_EQ(failure->subtasks_size(), 1);
  EXPECT_EQ(failure->subtasks(0).subtask_id(), "s3");
  EXPECT_EQ(failure->subtasks(0).reason(), "out of time");

  EXPECT_FALSE(PlanRoundFailureFromStatus(absl::FailedPreconditionError("no arm is available")).has_value());
  motion.subtask_id.clear();
  EXPECT_FALSE(PlanRoundFailureFromStatus(WithMotionFailure(absl::NotFoundError("x"), motion)).has_value());
}

}  // namespace
}  // namespace exs2d::coordinator
