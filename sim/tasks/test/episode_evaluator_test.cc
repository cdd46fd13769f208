// The reward metrics on hand-built scenes: tolerances at their edges, symmetry handling for kit yaws,
// one-object-per-target matching, stack contiguity and the zone penalty for wrong letters.
#include "sim/tasks/episode_evaluator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/tasks/kit_shape_table.h"
#include "sim/tasks/letter_table.h"
#include "sim/tasks/object_factory.h"

namespace exs2d::sim::tasks {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

TaskObject At(TaskObject object, double x, double y, double yaw = 0.0, double z = 0.0) {
  object.pose = {x, y, yaw};
  object.z_m = z;
  return object;
}

TaskObject Piece(const std::string& color, const std::string& shape) {
  const KitShapeSpec* spec = FindKitShape(shape);
  return *MakeStrokePiece("piece_" + color + "_" + shape, domain::ObjectCategory::kKitPiece, color, shape,
                          spec->strokes, kKitPieceHeightM, spec->yaw_symmetry_rad);
}

TaskObject Hole(const std::string& id, const std::string& shape) {
  const KitShapeSpec* spec = FindKitShape(shape);
  return MakeKitHole(id, shape, spec->strokes, spec->yaw_symmetry_rad, "kit");
}

// A kit episode: pieces[i] may go into any hole of its shape.
Episode KitEpisode(const std::vector<TaskObject>& holes, const std::vector<TaskObject>& pieces) {
  Episode episode;
  episode.family = "assemble-kit";
  episode.objects = holes;
  episode.objects.insert(episode.objects.end(), pieces.begin(), pieces.end());
  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kPose;
  goal.pos_tolerance_m = 0.01;
  goal.yaw_tolerance_rad = 15 * kDeg;
  for (const TaskObject& hole : holes) goal.target_ids.push_back(hole.id);
  for (const TaskObject& piece : pieces) {
    goal.object_ids.push_back(piece.id);
    std::vector<std::string> allowed;
    for (const TaskObject& hole : holes) {
      if (hole.label == piece.label) allowed.push_back(hole.id);
    }
    goal.allowed_targets.push_back(allowed);
  }
  episode.goals.push_back(goal);
  return episode;
}

double Reward(const Episode& episode, const ObjectPoseMap& poses) {
  auto evaluation = EvaluateEpisode(episode, poses);
  EXPECT_TRUE(evaluation.ok()) << evaluation.status();
  return evaluation.ok() ? evaluation->reward : -1.0;
}

TEST(KitPoseMetricTest, SquareRotatedAQuarterTurnStillFitsItsHole) {
  const Episode episode =
      KitEpisode({At(Hole("h1", "square"), 0.3, 0.0, 0.2, 0.005)}, {Piece("red", "square")});
  for (int quarter = -2; quarter <= 4; ++quarter) {
    ObjectPoseMap poses{{"piece_red_square", PoseFromSe2({0.3, 0.0, 0.2 + quarter * M_PI / 2}, 0.005)}};
    EXPECT_DOUBLE_EQ(Reward(episode, poses), 1.0) << quarter << " quarter turns";
  }
  ObjectPoseMap poses{{"piece_red_square", PoseFromSe2({0.3, 0.0, 0.2 + 45 * kDeg}, 0.005)}};
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 0.0);
}

TEST(KitPoseMetricTest, YawToleranceIsFifteenDegreesModuloTheSymmetry) {
  const Episode episode = KitEpisode(
      {At(Hole("h1", "rectangle"), 0.3, 0.0, 0.0, 0.005), At(Hole("h2", "L"), 0.4, 0.0, 0.0, 0.005)},
      {Piece("red", "rectangle"), Piece("blue", "L")});
  auto poses = [](double rectangle_yaw, double l_yaw) {
    return ObjectPoseMap{{"piece_red_rectangle", PoseFromSe2({0.3, 0.0, rectangle_yaw}, 0.005)},
                         {"piece_blue_L", PoseFromSe2({0.4, 0.0, l_yaw}, 0.005)}};
  };
  EXPECT_DOUBLE_EQ(Reward(episode, poses(M_PI + 14 * kDeg, 14 * kDeg)), 1.0);
  EXPECT_DOUBLE_EQ(Reward(episode, poses(M_PI / 2, 0.0)), 0.5) << "a rectangle is only half-turn symmetric";
  EXPECT_DOUBLE_EQ(Reward(episode, poses(0.0, M_PI)), 0.5) << "an L has no rotational symmetry";
  EXPECT_DOUBLE_EQ(Reward(episode, poses(16 * kDeg, -16 * kDeg)), 0.0);

  auto evaluation = EvaluateEpisode(episode, poses(0.0, 30 * kDeg));
  ASSERT_TRUE(evaluation.ok());
  EXPECT_THAT(evaluation->details[1].reason, HasSubstr("yaw error 30.0 deg"));
}

TEST(KitPoseMetricTest, PositionToleranceIsOneCentimetre) {
  const Episode episode = KitEpisode({At(Hole("h1", "plus"), 0.3, 0.0, 0.0, 0.005)}, {Piece("red", "plus")});
  EXPECT_DOUBLE_EQ(Reward(episode, {{"piece_red_plus", PoseFromSe2({0.3 + 0.0099, 0.0, 0.0}, 0.005)}}), 1.0);
  EXPECT_DOUBLE_EQ(Reward(episode, {{"piece_red_plus", PoseFromSe2({0.3, 0.0101, 0.0}, 0.005)}}), 0.0);
}

TEST(KitPoseMetricTest, SameShapePiecesMayTradeHolesButNotShareOne) {
  const Episode episode =
      KitEpisode({At(Hole("h1", "T"), 0.3, 0.0, 0.0, 0.005), At(Hole("h2", "T"), 0.3, 0.1, 0.0, 0.005)},
                 {Piece("red", "T"), Piece("blue", "T")});
  EXPECT_DOUBLE_EQ(Reward(episode, {{"piece_red_T", PoseFromSe2({0.3, 0.1, 0.0}, 0.005)},
                                    {"piece_blue_T", PoseFromSe2({0.3, 0.0, 0.0}, 0.005)}}),
                   1.0);
  auto evaluation = EvaluateEpisode(episode, {{"piece_red_T", PoseFromSe2({0.3, 0.0, 0.0}, 0.005)},
                                              {"piece_blue_T", PoseFromSe2({0.301, 0.0, 0.0}, 0.005)}});
  ASSERT_TRUE(evaluation.ok());
  EXPECT_DOUBLE_EQ(evaluation->reward, 0.5);
  EXPECT_THAT(evaluation->details[1].reason, HasSubstr("taken by another object"));
}

TEST(KitPoseMetricTest, YawIsReadFromTheFullOrientation) {
  const Episode episode = KitEpisode({At(Hole("h1", "T"), 0.3, 0.0, 0.5, 0.005)}, {Piece("red", "T")});
  ObjectPose3 pose;
  pose.position_m = Eigen::Vector3d(0.3, 0.0, 0.005);
  // Slightly tilted but turned to the hole's yaw.
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                                        Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  EXPECT_DOUBLE_EQ(Reward(episode, {{"piece_red_T", pose}}), 1.0);
}

Episode BowlEpisode() {
  Episode episode;
  episode.family = "blocks-in-bowls";
  episode.objects = {At(*MakeBowl("bowl_red", "red"), 0.3, 0.0), At(*MakeBowl("bowl_blue", "blue"), 0.3, 0.2),
                     At(*MakeBlock("block_red", "red"), 0.2, -0.3),
                     At(*MakeBlock("block_blue", "blue"), 0.2, 0.3)};
  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kPose;
  goal.pos_tolerance_m = 0.05;
  goal.target_ids = {"bowl_red", "bowl_blue"};
  goal.object_ids = {"block_red", "block_blue"};
  goal.allowed_targets = {{"bowl_red"}, {"bowl_blue"}};
  episode.goals.push_back(goal);
  return episode;
}

TEST(BowlPoseMetricTest, FiveCentimetresAnyYawMatchingColourOnly) {
  const Episode episode = BowlEpisode();
  EXPECT_DOUBLE_EQ(Reward(episode, InitialPoses(episode)), 0.0);
  EXPECT_DOUBLE_EQ(Reward(episode, {{"block_red", PoseFromSe2({0.3 + 0.049, 0.0, 0.7}, 0.003)},
                                    {"block_blue", PoseFromSe2({0.3, 0.2 - 0.03, -2.0}, 0.003)}}),
                   1.0);
  EXPECT_DOUBLE_EQ(Reward(episode, {{"block_red", PoseFromSe2({0.3, 0.051, 0.0}, 0.003)},
                                    {"block_blue", PoseFromSe2({0.3, 0.2, 0.0}, 0.003)}}),
                   0.5);
  // Swapped colours earn nothing.
  EXPECT_DOUBLE_EQ(Reward(episode, {{"block_red", PoseFromSe2({0.3, 0.2, 0.0}, 0.003)},
                                    {"block_blue", PoseFromSe2({0.3, 0.0, 0.0}, 0.003)}}),
                   0.0);
}

TEST(BowlPoseMetricTest, FixedBowlsMayBeOmittedAndUnknownIdsAreIgnored) {
  const Episode episode = BowlEpisode();
  ObjectPoseMap poses{{"block_red", PoseFromSe2({0.3, 0.0, 0.0}, 0.003)},
                      {"block_blue", PoseFromSe2({0.2, 0.3, 0.0}, 0.0)},
                      {"left_arm_link3", PoseFromSe2({0.0, 0.0, 0.0}, 0.5)}};
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 0.5);
}

TEST(BowlPoseMetricTest, ZeroQuaternionIsInvalidArgument) {
  const Episode episode = BowlEpisode();
  ObjectPoseMap poses = InitialPoses(episode);
  poses["block_red"].orientation = Eigen::Quaterniond(0, 0, 0, 0);
  auto evaluation = EvaluateEpisode(episode, poses);
  ASSERT_EQ(evaluation.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(evaluation.status().message(), HasSubstr("block_red"));
}

Episode StackEpisode() {
  Episode episode;
  episode.family = "stack-blocks-in-zone";
  episode.objects = {At(*MakeZone("zone_green", "green", 0.12), 0.3, 0.0, 0.3),
                     At(*MakeBlock("a", "red"), 0.2, 0.3), At(*MakeBlock("b", "blue"), 0.2, -0.3),
                     At(*MakeBlock("c", "yellow"), 0.4, 0.3)};
  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kStack;
  goal.object_ids = {"a", "b", "c"};
  goal.target_ids = {"zone_green"};
  goal.level_height_m = 0.04;
  goal.z_tolerance_m = 0.015;
  goal.zone_half_x_m = 0.06;
  goal.zone_half_y_m = 0.06;
  episode.goals.push_back(goal);
  return episode;
}

ObjectPoseMap Stack(double za, double zb, double zc, double xa = 0.3) {
  return {{"a", PoseFromSe2({xa, 0.0, 0.0}, za)},
          {"b", PoseFromSe2({0.3, 0.0, 0.1}, zb)},
          {"c", PoseFromSe2({0.3, 0.0, 0.2}, zc)}};
}

TEST(StackMetricTest, AnyOrderOfACompleteStackIsSuccess) {
  const Episode episode = StackEpisode();
  EXPECT_DOUBLE_EQ(Reward(episode, Stack(0.0, 0.04, 0.08)), 1.0);
  EXPECT_DOUBLE_EQ(Reward(episode, Stack(0.08, 0.0, 0.04)), 1.0);
  EXPECT_DOUBLE_EQ(Reward(episode, Stack(0.0, 0.04 + 0.014, 0.08 - 0.014)), 1.0);
}

TEST(StackMetricTest, PartialStacksEarnPerBlockFromTheBottom) {
  const Episode episode = StackEpisode();
  ObjectPoseMap two = Stack(0.0, 0.04, 0.0);
  two["c"] = PoseFromSe2({0.45, 0.3, 0.0}, 0.0);
  EXPECT_NEAR(Reward(episode, two), 2.0 / 3.0, 1e-12);
  // Side by side on the zone floor: one level, one block.
  ObjectPoseMap side_by_side = Stack(0.0, 0.0, 0.0, 0.3);
  side_by_side["b"] = PoseFromSe2({0.3, 0.045, 0.0}, 0.0);
  side_by_side["c"] = PoseFromSe2({0.45, 0.3, 0.0}, 0.0);
  auto evaluation = EvaluateEpisode(episode, side_by_side);
  ASSERT_TRUE(evaluation.ok());
  EXPECT_NEAR(evaluation->reward, 1.0 / 3.0, 1e-12);
  EXPECT_THAT(evaluation->details[1].reason, HasSubstr("already taken by a"));
}

TEST(StackMetricTest, HeightOutsideToleranceOrXyOutsideTheZoneEarnsNothing) {
  const Episode episode = StackEpisode();
  EXPECT_NEAR(Reward(episode, Stack(0.0, 0.04 + 0.016, 0.08 + 0.016)), 1.0 / 3.0, 1e-12);
  // The zone is turned by 0.3 rad: 0.065 m along its own x axis is outside, along world x it depends.
  ObjectPoseMap outside = Stack(0.0, 0.04, 0.08);
  const Eigen::Vector2d zone_x(std::cos(0.3), std::sin(0.3));
  outside["a"] = PoseFromSe2({0.3 + 0.065 * zone_x.x(), 0.065 * zone_x.y(), 0.0}, 0.0);
  auto evaluation = EvaluateEpisode(episode, outside);
  ASSERT_TRUE(evaluation.ok());
  EXPECT_DOUBLE_EQ(evaluation->reward, 0.0) << "without a bottom block nothing above counts";
  EXPECT_THAT(evaluation->details[0].reason, HasSubstr("outside"));
  EXPECT_THAT(evaluation->details[1].reason, HasSubstr("level 0 below it holds no block"));
}

Episode LetterEpisode() {
  Episode episode;
  episode.family = "symmetric-letters";
  auto letter = [](const std::string& label, const std::string& color, double x, double y) {
    return At(*MakeStrokePiece("letter_" + label, domain::ObjectCategory::kLetter, color, label,
                               FindLetter(label)->strokes, kLetterHeightM, 2 * M_PI),
              x, y);
  };
  episode.objects = {At(*MakeZone("zone_blue", "blue", 0.15), 0.3, 0.0), letter("E", "red", 0.2, 0.3),
                     letter("H", "green", 0.2, -0.3), letter("F", "yellow", 0.4, 0.3)};
  Goal goal;
  goal.id = "g1";
  goal.metric = GoalMetric::kZone;
  goal.object_ids = {"letter_E", "letter_H"};
  goal.excluded_object_ids = {"letter_F"};
  goal.target_ids = {"zone_blue"};
  goal.zone_half_x_m = 0.075;
  goal.zone_half_y_m = 0.075;
  episode.goals.push_back(goal);
  return episode;
}

TEST(ZoneMetricTest, TargetsEarnAndAWrongLetterCostsAsMuch) {
  const Episode episode = LetterEpisode();
  ObjectPoseMap poses = InitialPoses(episode);
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 0.0);
  poses["letter_E"] = PoseFromSe2({0.27, -0.03, 1.0}, 0.0);
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 0.5);
  poses["letter_H"] = PoseFromSe2({0.33, 0.03, 2.0}, 0.0);
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 1.0);
  poses["letter_F"] = PoseFromSe2({0.33, -0.03, 0.0}, 0.0);
  auto evaluation = EvaluateEpisode(episode, poses);
  ASSERT_TRUE(evaluation.ok());
  EXPECT_DOUBLE_EQ(evaluation->reward, 0.5);
  EXPECT_FALSE(evaluation->success);
  EXPECT_FALSE(evaluation->details[2].satisfied);
  EXPECT_THAT(evaluation->details[2].reason, HasSubstr("should stay out"));
  // Never below zero.
  poses = InitialPoses(episode);
  poses["letter_F"] = PoseFromSe2({0.3, 0.0, 0.0}, 0.0);
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 0.0);
}

TEST(ZoneMetricTest, CreditIsTheFractionOfPointsInside) {
  const Episode episode = LetterEpisode();
  ObjectPoseMap poses = InitialPoses(episode);
  // The H straddles the zone's +y border at its centre line: half its points are in.
  poses["letter_H"] = PoseFromSe2({0.3, 0.075, 0.0}, 0.0);
  EXPECT_NEAR(Reward(episode, poses), 0.25, 0.03);
  // Held high above the zone does not count (Ravens' z <= 0.3 m).
  poses["letter_H"] = PoseFromSe2({0.3, 0.0, 0.0}, 0.35);
  EXPECT_DOUBLE_EQ(Reward(episode, poses), 0.0);
}

}  // namespace
}  // namespace exs2d::sim::tasks
