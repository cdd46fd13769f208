#include "services/subtask_generator/backends/rules/rules_backend.h"

#include <map>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/subtask_generator/backends/rules/test/scenes.h"
#include "services/subtask_generator/plan_validator.h"

namespace exs2d::subtask {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Pair;
using ::testing::UnorderedElementsAre;

std::unique_ptr<RulesBackend> Backend(const RulesBackendConfig& config = {}) {
  auto backend = RulesBackend::Create(config);
  EXPECT_TRUE(backend.ok()) << backend.status();
  return *std::move(backend);
}

absl::StatusOr<SubtaskPlan> Generate(const domain::SceneDescription& scene, absl::string_view instruction,
                                     const RulesBackendConfig& config = {}) {
  return Backend(config)->GenerateSubtasks(EncodedImage{}, scene, instruction, absl::InfiniteFuture());
}

// pick id -> target id.
std::map<std::string, std::string> Placements(const SubtaskPlan& plan) {
  std::map<std::string, std::string> placements;
  for (const domain::Subtask& subtask : plan.subtasks) placements[subtask.pick.object_id] = subtask.target.object_id;
  return placements;
}

class StackPhrasingTest : public ::testing::TestWithParam<const char*> {};

TEST_P(StackPhrasingTest, BuildsOneChainLargestFirstThenInSceneOrder) {
  domain::SceneDescription scene = testing::StackScene();
  scene.objects[1].size_x_m = scene.objects[1].size_y_m = 0.05;  // block_red is the largest.
  const auto plan = Generate(scene, GetParam());
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->subtasks.size(), 3u);
  EXPECT_EQ(plan->backend, "rules");
  const auto& s = plan->subtasks;
  EXPECT_EQ(s[0].pick.object_id, "block_red");
  EXPECT_EQ(s[0].target.object_id, "zone_green");
  EXPECT_THAT(s[0].predecessors, IsEmpty());
  EXPECT_EQ(s[1].pick.object_id, "block_blue");
  EXPECT_EQ(s[1].target.object_id, "block_red");
  EXPECT_THAT(s[1].predecessors, ElementsAre(s[0].id));
  EXPECT_EQ(s[2].pick.object_id, "block_yellow");
  EXPECT_EQ(s[2].target.object_id, "block_blue");
  EXPECT_THAT(s[2].predecessors, ElementsAre(s[1].id));
  EXPECT_EQ(s[0].text, "put the red block on the green zone");
  EXPECT_EQ(s[1].text, "put the blue block on the red block");
}

INSTANTIATE_TEST_SUITE_P(Phrasings, StackPhrasingTest,
                         ::testing::Values("stack all the blocks on the green zone",
                                           "Stack all the blocks on the green zone.",
                                           "pile the blocks on top of each other in the green zone",
                                           "build a tower of all the blocks on the green zone",
                                           "On the green zone, stack every block.",
                                           "put all the cubes on top of one another in the green area",
                                           "place the blocks in a stack on the green zone",
                                           "Please stack the three blocks onto the green zone",
                                           "could you stack every cube in the green region",
                                           "put every block on the green zone, one on top of another",
                                           "pile all the blocks up on the green zone",
                                           "I want you to build a tower of all the cubes in the green region.",
                                           "robot, try to pile every block onto the green area"));

TEST(RulesBackendTest, StackOrderFollowsConfig) {
  RulesBackendConfig config;
  config.stack_order = StackOrder::kFarthestFirst;
  auto plan = Generate(testing::StackScene(), "stack all the blocks on the green zone", config);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks[0].pick.object_id, "block_yellow");
  config.stack_order = StackOrder::kNearestFirst;
  plan = Generate(testing::StackScene(), "stack all the blocks on the green zone", config);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks[0].pick.object_id, "block_red");
  config.stack_order = StackOrder::kSceneOrder;
  plan = Generate(testing::StackScene(), "stack all the blocks on the green zone", config);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks[0].pick.object_id, "block_blue");
}

TEST(RulesBackendTest, StackOnABlockUsesItAsTheBase) {
  const auto plan = Generate(testing::StackScene(), "stack the other blocks on top of the yellow block");
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->subtasks.size(), 2u);
  EXPECT_EQ(plan->subtasks[0].target.object_id, "block_yellow");
}

class MatchingBowlPhrasingTest : public ::testing::TestWithParam<const char*> {};

TEST_P(MatchingBowlPhrasingTest, PutsEachBlockInTheBowlOfItsColourAndSkipsDistractors) {
  const auto plan = Generate(testing::BowlScene(), GetParam());
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_red", "bowl_red"), Pair("block_blue", "bowl_blue"),
                                                      Pair("block_gray", "bowl_gray")));
  for (const domain::Subtask& subtask : plan->subtasks) EXPECT_THAT(subtask.predecessors, IsEmpty());
}

INSTANTIATE_TEST_SUITE_P(Phrasings, MatchingBowlPhrasingTest,
                         ::testing::Values("put the blocks in the bowls with matching colors",
                                           "place every block into the bowl of the same colour",
                                           "put each block in a bowl that has the same colour as the block",
                                           "sort the blocks into the bowls by colour",
                                           "put the blocks in the matching bowls",
                                           "Into the bowls of matching colours, put all the blocks.",
                                           "put every cube into the bowl whose color matches",
                                           "Place all blocks in bowls of the same color."));

TEST(RulesBackendTest, BritishGreyIsGray) {
  const auto plan = Generate(testing::BowlScene(), "put the grey block in the grey bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_gray", "bowl_gray")));
  EXPECT_EQ(plan->subtasks[0].text, "put the gray block in the gray bowl");
}

TEST(RulesBackendTest, DifferentColourGoesToAnotherBowl) {
  const auto plan = Generate(testing::BowlScene(), "put each block in a bowl of a different colour");
  ASSERT_TRUE(plan.ok()) << plan.status();
  for (const domain::Subtask& subtask : plan->subtasks) EXPECT_NE(subtask.pick.color, subtask.target.color);
  EXPECT_EQ(plan->subtasks.size(), 4u);
}

TEST(RulesBackendTest, RedBlocksInABlueBowlGetOneBowlEach) {
  const auto plan = Generate(testing::RedInBlueScene(), "put the red blocks in a blue bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan),
              UnorderedElementsAre(Pair("block_red_0", "bowl_blue_0"), Pair("block_red_1", "bowl_blue_1")));
}

TEST(RulesBackendTest, AllRedBlocksInTheYellowBowlShareIt) {
  const auto plan = Generate(testing::RedInBlueScene(), "put all the red blocks in the yellow bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan),
              UnorderedElementsAre(Pair("block_red_0", "bowl_yellow"), Pair("block_red_1", "bowl_yellow")));
}

class HorizontalSymmetryPhrasingTest : public ::testing::TestWithParam<const char*> {};

TEST_P(HorizontalSymmetryPhrasingTest, PicksBOE) {
  const auto plan = Generate(testing::LetterScene(), GetParam());
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("letter_E", "zone_blue"), Pair("letter_B", "zone_blue"),
                                                      Pair("letter_O", "zone_blue")));
}

INSTANTIATE_TEST_SUITE_P(Phrasings, HorizontalSymmetryPhrasingTest,
                         ::testing::Values("put the letters with a horizontal axis of symmetry in the blue zone",
                                           "put the letters that are symmetric top to bottom into the blue zone",
                                           "move the horizontally symmetric letters to the blue zone",
                                           "Put the letters symmetric about a horizontal axis in the blue area.",
                                           "in the blue zone, place every letter that has a horizontal line of symmetry",
                                           "put all letters with horizontal symmetry on the blue zone",
                                           "place the letters whose top and bottom halves mirror each other in "
                                           "the blue zone",
                                           "find the letters with a horizontal line of symmetry and put them in "
                                           "the blue zone",
                                           "move every letter that is symmetric about a horizontal axis into the "
                                           "blue zone"));

TEST(RulesBackendTest, NegatedAndVerticalSymmetry) {
  auto plan = Generate(testing::LetterScene(), "put the letters without a horizontal axis of symmetry in the blue zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("letter_R", "zone_blue"), Pair("letter_A", "zone_blue")));
  plan = Generate(testing::LetterScene(), "put the letters with a vertical axis of symmetry in the blue zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("letter_A", "zone_blue"), Pair("letter_O", "zone_blue")));
}

TEST(RulesBackendTest, SymmetryWithoutAxisIsInvalidAndSaysSo) {
  const auto plan = Generate(testing::LetterScene(), "put the symmetric letters in the blue zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("axis"));
}

TEST(RulesBackendTest, KitHoleByShapeAndLocation) {
  auto plan = Generate(testing::KitScene(), "put the red E in the left E hole");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("piece_red_E", "hole_0")));
  EXPECT_EQ(plan->subtasks[0].text, "put the red E in the left E hole");
  plan = Generate(testing::KitScene(), "Put the blue letter E into the E-shaped slot on the right.");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("piece_blue_E", "hole_2")));
  EXPECT_EQ(plan->subtasks[0].text, "put the blue E in the right E hole");
  plan = Generate(testing::KitScene(), "put the green cross in its hole");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("piece_green_plus", "hole_1")));
  EXPECT_EQ(plan->subtasks[0].text, "put the green plus in the plus hole");
}

class AssembleKitPhrasingTest : public ::testing::TestWithParam<const char*> {};

TEST_P(AssembleKitPhrasingTest, EveryPieceGoesToAHoleOfItsShape) {
  const auto plan = Generate(testing::KitScene(), GetParam());
  ASSERT_TRUE(plan.ok()) << plan.status();
  const auto placements = Placements(*plan);
  ASSERT_EQ(placements.size(), 5u);
  EXPECT_EQ(placements.at("piece_green_plus"), "hole_1");
  EXPECT_EQ(placements.at("piece_yellow_star"), "hole_3");
  EXPECT_EQ(placements.at("piece_purple_ring"), "hole_4");
  EXPECT_NE(placements.at("piece_red_E"), placements.at("piece_blue_E"));
  EXPECT_TRUE(ValidatePlan(plan->subtasks, testing::KitScene()).ok());
}

INSTANTIATE_TEST_SUITE_P(Phrasings, AssembleKitPhrasingTest,
                         ::testing::Values("assemble the kit", "Assemble the kit.", "please complete the kit",
                                           "put all the blocks inside the holes they fit in",
                                           "put every piece in its matching hole",
                                           "fill the kit with the pieces",
                                           "put the shapes into their corresponding slots",
                                           "put each piece into the kit hole of the same shape",
                                           "put the red E in the left E hole, the blue E in the right E hole, the "
                                           "green plus in the plus hole, the yellow star in the star hole and the "
                                           "purple ring in the ring hole"));

TEST(RulesBackendTest, ListOfPlacementsKeepsEachItem) {
  const auto plan = Generate(testing::KitScene(),
                             "put the red E in the right E hole, the blue E in the left E hole and the green plus "
                             "in the plus hole");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("piece_red_E", "hole_2"), Pair("piece_blue_E", "hole_0"),
                                                      Pair("piece_green_plus", "hole_1")));
  EXPECT_EQ(plan->subtasks[2].id, "s3");
}

TEST(RulesBackendTest, ListAfterAVocative) {
  const auto plan = Generate(testing::KitScene(), "robot, put the red E in the right E hole and the blue E in the left E slot.");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("piece_red_E", "hole_2"), Pair("piece_blue_E", "hole_0")));
}

TEST(RulesBackendTest, ListThatMovesAnObjectTwiceIsInvalid) {
  const auto plan = Generate(testing::KitScene(), "put the red E in the right E hole and the red E in the left E hole");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("again"));
}

TEST(RulesBackendTest, UnknownInstructionIsInvalidArgumentSayingWhatWasUnderstood) {
  auto plan = Generate(testing::BowlScene(), "make me a sandwich");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("not understood"));
  plan = Generate(testing::BowlScene(), "put the red block in the fridge");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("understood: put [the red block]"));
  EXPECT_THAT(plan.status().message(), HasSubstr("fridge"));
  plan = Generate(testing::BowlScene(), "   ");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RulesBackendTest, MissingObjectIsFailedPrecondition) {
  auto plan = Generate(testing::StackScene(), "stack all the blocks on the purple zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("purple zone"));
  plan = Generate(testing::StackScene(), "put the orange block in the green zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(RulesBackendTest, BadSceneIsInvalidArgument) {
  domain::SceneDescription scene = testing::StackScene();
  scene.objects[1].id = scene.objects[0].id;
  EXPECT_EQ(Generate(scene, "stack all the blocks on the green zone").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(RulesBackendTest, ExpiredDeadline) {
  EXPECT_EQ(Backend()
                ->GenerateSubtasks(EncodedImage{}, testing::StackScene(), "stack the blocks", absl::InfinitePast())
                .status()
                .code(),
            absl::StatusCode::kDeadlineExceeded);
}

TEST(RulesBackendTest, DescribeSceneListsObjects) {
  const auto caption = Backend()->DescribeScene(EncodedImage{}, testing::RedInBlueScene(), absl::InfiniteFuture());
  ASSERT_TRUE(caption.ok()) << caption.status();
  EXPECT_EQ(caption->text, "The table holds 2 red blocks, a green block, 2 blue bowls and a yellow bowl.");
}

TEST(RulesBackendTest, InferPrecedenceOrdersPlacementsOnMovedObjects) {
  auto plan = Generate(testing::StackScene(), "stack all the blocks on the green zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::vector<domain::Subtask> subtasks = plan->subtasks;
  for (domain::Subtask& subtask : subtasks) subtask.predecessors.clear();
  const auto inferred =
      Backend()->InferPrecedence(subtasks, EncodedImage{}, testing::StackScene(), absl::InfiniteFuture());
  ASSERT_TRUE(inferred.ok()) << inferred.status();
  EXPECT_THAT(inferred->subtasks[0].predecessors, IsEmpty());
  EXPECT_THAT(inferred->subtasks[1].predecessors, ElementsAre("s1"));
  EXPECT_THAT(inferred->subtasks[2].predecessors, ElementsAre("s2"));
}

TEST(RulesBackendTest, CreateRejectsBadVocabulary) {
  RulesBackendConfig config;
  config.color_synonyms["crimson"] = "scarlet";
  EXPECT_EQ(RulesBackend::Create(config).status().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.left_direction_x = 2.0;
  EXPECT_EQ(RulesBackend::Create(config).status().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.colors.push_back("crimson");
  config.color_synonyms["scarlet"] = "crimson";
  EXPECT_TRUE(RulesBackend::Create(config).ok());
}

TEST(RulesBackendTest, ColourVocabularyComesFromConfig) {
  RulesBackendConfig config;
  config.colors.push_back("crimson");
  config.color_synonyms["scarlet"] = "crimson";
  domain::SceneDescription scene = testing::StackScene();
  scene.objects[1].color = "crimson";
  const auto plan = Generate(scene, "put the scarlet block in the green zone", config);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks[0].pick.object_id, "block_red");
}

}  // namespace
}  // namespace exs2d::subtask
