// The typed motion failure (motion_failure.h): how a colliding body pair is classified (which arm fails,
// against what), which end of the action a phase belongs to, and the round trip through a status payload.
#include "services/coordinator/motion/motion_failure.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace exs2d::coordinator {
namespace {

const std::vector<std::string> kArms = {"left", "right"};

TEST(MotionFailureTest, TheActingArmFailsAgainstTheParkedOtherArm) {
  // The parked arm's body comes first in the checker's pair: the acting arm is still the one that fails.
  const MotionFailure failure = FailureFromContact("right/link2", "left/link3", kArms, {"left"}, {});
  EXPECT_EQ(failure.arm, "left");
  EXPECT_EQ(failure.body, "left/link3");
  EXPECT_EQ(failure.obstacle, "right/link2");
  EXPECT_EQ(failure.against, Obstruction::kOtherArm);
}

TEST(MotionFailureTest, AHeldObjectOfTheOtherArmCountsAsTheOtherArm) {
  const MotionFailure failure =
      FailureFromContact("left/link6", "right/held:block_red_0", kArms, {"left", "right"}, {"block_red_0"});
  EXPECT_EQ(failure.arm, "left");
  EXPECT_EQ(failure.against, Obstruction::kOtherArm);
}

TEST(MotionFailureTest, ObstaclesAreClassifiedByWhatTheyAre) {
  const std::set<std::string> scene = {"block_red_0", "bowl_blue"};
  EXPECT_EQ(FailureFromContact("left/link3", "left/link5", kArms, {"left"}, scene).against,
            Obstruction::kOwnArm);
  EXPECT_EQ(FailureFromContact("bowl_blue", "right/link4", kArms, {"right"}, scene).against,
            Obstruction::kSceneObject);
  EXPECT_EQ(FailureFromContact("bowl_blue", "right/link4", kArms, {"right"}, scene).obstacle, "bowl_blue");
  EXPECT_EQ(FailureFromContact("right/held:block_red_0", "table", kArms, {"right"}, scene).against,
            Obstruction::kEnvironment);
  EXPECT_EQ(FailureFromContact("left/tool_tip", "safety_envelope", kArms, {"left"}, scene).against,
            Obstruction::kSafetyEnvelope);
  // Without an acting arm involved, whichever arm's body it is.
  const MotionFailure idle = FailureFromContact("table", "right/link6", kArms, {"left"}, scene);
  EXPECT_EQ(idle.arm, "right");
  EXPECT_EQ(idle.obstacle, "table");
}

TEST(MotionFailureTest, PhasesBelongToThePickOrThePlaceEnd) {
  MotionFailure failure;
  for (ActionPhase phase :
       {ActionPhase::kPickHover, ActionPhase::kPickDescent, ActionPhase::kGrasp, ActionPhase::kPickAscent}) {
    failure.phase = phase;
    EXPECT_TRUE(failure.at_pick()) << PhaseName(phase);
    EXPECT_FALSE(failure.at_place()) << PhaseName(phase);
  }
  for (ActionPhase phase : {ActionPhase::kPlaceHover, ActionPhase::kPlaceDescent, ActionPhase::kRelease,
                            ActionPhase::kPlaceAscent}) {
    failure.phase = phase;
    EXPECT_TRUE(failure.at_place()) << PhaseName(phase);
    EXPECT_FALSE(failure.at_pick()) << PhaseName(phase);
  }
  for (ActionPhase phase : {ActionPhase::kUnknown, ActionPhase::kSecondPick, ActionPhase::kPark}) {
    failure.phase = phase;
    EXPECT_FALSE(failure.at_pick() || failure.at_place()) << PhaseName(phase);
  }
}

TEST(MotionFailureTest, PhaseNamesAreTheTrajectoryPhaseNames) {
  EXPECT_EQ(PhaseName(ActionPhase::kPickHover), "hover");
  EXPECT_EQ(PhaseName(ActionPhase::kPickDescent), "descend");
  EXPECT_EQ(PhaseName(ActionPhase::kPickAscent), "lift");
  EXPECT_EQ(PhaseName(ActionPhase::kPlaceHover), "transport");
  EXPECT_EQ(PhaseName(ActionPhase::kPlaceDescent), "descend_to_place");
  EXPECT_EQ(PhaseName(ActionPhase::kPlaceAscent), "retreat");
  EXPECT_EQ(PhaseName(ActionPhase::kPark), "park");
}

TEST(MotionFailureTest, RoundTripsThroughTheStatusPayload) {
  MotionFailure failure;
  failure.subtask_id = "s3";
  failure.arm = "left";
  failure.phase = ActionPhase::kPlaceHover;
  failure.against = Obstruction::kOtherArm;
  failure.body = "left/link3";
  failure.obstacle = "right/line\nbreak";
  const absl::Status status = WithMotionFailure(absl::NotFoundError("move to place hover: ..."), failure);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(status.message(), "move to place hover: ...");
  std::optional<MotionFailure> back = MotionFailureFromStatus(status);
  ASSERT_TRUE(back.has_value());
  failure.obstacle = "right/line break";
  EXPECT_EQ(*back, failure);
  EXPECT_FALSE(MotionFailureFromStatus(absl::NotFoundError("no payload")).has_value());
  EXPECT_TRUE(WithMotionFailure(absl::OkStatus(), failure).ok());
}

TEST(MotionFailureTest, DescriptionNamesArmPhaseAndObstacle) {
  MotionFailure failure;
  failure.arm = "left";
  failure.phase = ActionPhase::kPlaceHover;
  failure.against = Obstruction::kOtherArm;
  failure.body = "left/link3";
  failure.obstacle = "right/link2";
  EXPECT_EQ(DescribeMotionFailure(failure), "left at transport against other_arm right/link2 (left/link3)");
}

}  // namespace
}  // namespace exs2d::coordinator
