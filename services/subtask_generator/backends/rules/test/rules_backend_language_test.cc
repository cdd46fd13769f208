// Issue 20 ("every word counts"): the rules backend on quantities, sequencing, relations, synonyms, negation,
// fillers and refusals. Each example of the "Why" is one test here.
#include <map>
#include <set>
#include <string>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/subtask_generator/backends/rules/rules_backend.h"
#include "services/subtask_generator/backends/rules/test/scenes.h"

namespace exs2d::subtask {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::Pair;
using ::testing::UnorderedElementsAre;

absl::StatusOr<SubtaskPlan> Generate(const domain::SceneDescription& scene, absl::string_view instruction) {
  auto backend = RulesBackend::Create(RulesBackendConfig{});
  EXPECT_TRUE(backend.ok()) << backend.status();
  return (*backend)->GenerateSubtasks(EncodedImage{}, scene, instruction, absl::InfiniteFuture());
}

std::map<std::string, std::string> Placements(const SubtaskPlan& plan) {
  std::map<std::string, std::string> placements;
  for (const domain::Subtask& subtask : plan.subtasks) placements[subtask.pick.object_id] = subtask.target.object_id;
  return placements;
}

// Edges as (earlier pick id, later pick id).
std::set<std::pair<std::string, std::string>> Edges(const SubtaskPlan& plan) {
  std::map<std::string, std::string> pick_of;
  for (const domain::Subtask& subtask : plan.subtasks) pick_of[subtask.id] = subtask.pick.object_id;
  std::set<std::pair<std::string, std::string>> edges;
  for (const domain::Subtask& subtask : plan.subtasks) {
    for (const std::string& predecessor : subtask.predecessors) edges.insert({pick_of[predecessor], subtask.pick.object_id});
  }
  return edges;
}

// The bowl scene has three colour-matched pairs (red, blue, gray), a purple block and a green bowl.
TEST(RulesLanguageTest, TwoOfTheBlocksIsExactlyTwoSubtasks) {
  const auto plan = Generate(testing::BowlScene(), "put two of the blocks in bowls with the same color");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_red", "bowl_red"), Pair("block_blue", "bowl_blue")));
}

TEST(RulesLanguageTest, StartingWithTheRedOneMovesAllBlocksRedFirst) {
  const auto plan =
      Generate(testing::BowlScene(), "Place the blocks into the matching coloured bowls, starting with the red one.");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_red", "bowl_red"), Pair("block_blue", "bowl_blue"),
                                                      Pair("block_gray", "bowl_gray")));
  EXPECT_THAT(Edges(*plan), UnorderedElementsAre(Pair("block_red", "block_blue"), Pair("block_red", "block_gray")));
}

TEST(RulesLanguageTest, LettersThatLookTheSameUpsideDownAreOnlyThose) {
  // E R B A O: only O looks the same turned upside down.
  auto plan = Generate(testing::LetterScene(), "move the letters that look the same upside down into the blue zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("letter_O", "zone_blue")));
  // Without such a letter the qualifier is named in the refusal, never dropped.
  domain::SceneDescription scene = testing::LetterScene();
  scene.objects.erase(scene.objects.begin() + 4);  // letter_O
  plan = Generate(scene, "move the letters that look the same upside down into the blue zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("look the same upside down"));
}

TEST(RulesLanguageTest, MatchEveryBlockToItsBowlByColour) {
  const auto plan = Generate(testing::BowlScene(), "match every block to its bowl by color");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_red", "bowl_red"), Pair("block_blue", "bowl_blue"),
                                                      Pair("block_gray", "bowl_gray")));
}

TEST(RulesLanguageTest, FitAllThePiecesIntoTheirHolesInTheKit) {
  const auto plan = Generate(testing::KitScene(), "fit all the pieces into their holes in the kit");
  ASSERT_TRUE(plan.ok()) << plan.status();
  const auto placements = Placements(*plan);
  ASSERT_EQ(placements.size(), 5u);
  EXPECT_EQ(placements.at("piece_green_plus"), "hole_1");
  EXPECT_EQ(placements.at("piece_yellow_star"), "hole_3");
  EXPECT_EQ(placements.at("piece_purple_ring"), "hole_4");
  EXPECT_THAT((std::set<std::string>{placements.at("piece_red_E"), placements.at("piece_blue_E")}),
              UnorderedElementsAre("hole_0", "hole_2"));
}

TEST(RulesLanguageTest, SquareIsAZone) {
  auto plan = Generate(testing::StackScene(), "stack all the blocks on the green square");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks.front().target.object_id, "zone_green");
  plan = Generate(testing::StackScene(), "put the red block in the green square zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_red", "zone_green")));
}

TEST(RulesLanguageTest, SequencingWordsBecomePredecessorEdges) {
  for (const char* instruction : {
           "first put the red block in the red bowl, then put the blue block in the blue bowl",
           "put the red block in the red bowl and then put the blue block in the blue bowl",
           "put the blue block in the blue bowl after you put the red block in the red bowl",
           "after putting the red block in the red bowl, put the blue block in the blue bowl",
           "put the red block in the red bowl before the blue block goes in the blue bowl",
           "before you put the blue block in the blue bowl, put the red block in the red bowl",
           "put the red block in the red bowl first, then the blue block in the blue bowl",
           "Put the red block in the red bowl. Then put the blue block in the blue bowl.",
           "put the red block in the red bowl, then the blue one",
       }) {
    const auto plan = Generate(testing::BowlScene(), instruction);
    ASSERT_TRUE(plan.ok()) << instruction << ": " << plan.status();
    EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_red", "bowl_red"), Pair("block_blue", "bowl_blue")))
        << instruction;
    EXPECT_THAT(Edges(*plan), ElementsAre(Pair("block_red", "block_blue"))) << instruction;
  }
}

TEST(RulesLanguageTest, ThreeClausesWithFinallyAndTheRest) {
  auto plan = Generate(testing::BowlScene(),
                       "put the red block in the red bowl, then the blue block in the blue bowl, and finally the gray "
                       "block in the gray bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Edges(*plan), UnorderedElementsAre(Pair("block_red", "block_blue"), Pair("block_blue", "block_gray")));
  plan = Generate(testing::BowlScene(),
                  "first put the gray block in the gray bowl, then put the rest of the blocks in the bowls of the same "
                  "colour");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_red", "bowl_red"), Pair("block_blue", "bowl_blue"),
                                                      Pair("block_gray", "bowl_gray")));
  EXPECT_THAT(Edges(*plan), UnorderedElementsAre(Pair("block_gray", "block_red"), Pair("block_gray", "block_blue")));
}

TEST(RulesLanguageTest, ListWithoutSequenceWordsHasNoEdges) {
  const auto plan =
      Generate(testing::BowlScene(), "put the red block in the red bowl and the blue block in the blue bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Edges(*plan), IsEmpty());
}

TEST(RulesLanguageTest, StackStartingWithABlockPutsItAtTheBottom) {
  const auto plan = Generate(testing::StackScene(), "stack all the blocks on the green zone, starting with the yellow one");
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->subtasks.size(), 3u);
  EXPECT_EQ(plan->subtasks[0].pick.object_id, "block_yellow");
  EXPECT_EQ(plan->subtasks[0].target.object_id, "zone_green");
  EXPECT_EQ(plan->subtasks[1].target.object_id, "block_yellow");
}

TEST(RulesLanguageTest, Quantities) {
  auto plan = Generate(testing::StackScene(), "put two blocks in the green zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_blue", "zone_green"), Pair("block_red", "zone_green")));
  plan = Generate(testing::StackScene(), "put one block in the green zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks.size(), 1u);
  plan = Generate(testing::StackScene(), "put a block in the green zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks.size(), 1u);
  plan = Generate(testing::StackScene(), "put 3 blocks in the green zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->subtasks.size(), 3u);
  plan = Generate(testing::StackScene(), "put all but one of the blocks in the green zone");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_blue", "zone_green"), Pair("block_red", "zone_green")));
  plan = Generate(testing::StackScene(), "put four blocks in the green zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("only 3"));
}

TEST(RulesLanguageTest, Negation) {
  for (const char* instruction : {"put the blocks in the bowls with matching colours except the red one",
                                  "put every block except the red block into the bowl of the same colour",
                                  "put all the blocks but the red one in the matching bowls",
                                  "put the blocks, but not the red one, in the bowls of the same colour",
                                  "place all blocks other than the red block in their bowls by colour"}) {
    const auto plan = Generate(testing::BowlScene(), instruction);
    ASSERT_TRUE(plan.ok()) << instruction << ": " << plan.status();
    EXPECT_THAT(Placements(*plan), UnorderedElementsAre(Pair("block_blue", "bowl_blue"), Pair("block_gray", "bowl_gray")))
        << instruction;
  }
}

TEST(RulesLanguageTest, SpatialRelationsFromScenePositions) {
  // block_purple (0.45, 0.40) is nearest the gray bowl (0.60, 0.30); left is +y.
  auto plan = Generate(testing::BowlScene(), "put the block next to the gray bowl in the green bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_purple", "bowl_green")));
  plan = Generate(testing::BowlScene(), "put the block to the left of the blue block in the green bowl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_gray", "bowl_green")));
  plan = Generate(testing::BowlScene(), "put the red block in the bowl nearest to the purple block");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_red", "bowl_gray")));
  plan = Generate(testing::BowlScene(), "put the block right of the blue block in the bowl closest to it");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_red", "bowl_blue")));
  plan = Generate(testing::BowlScene(), "put the block next to the brown bowl in the green bowl");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("the scene has no brown bowl"));
}

TEST(RulesLanguageTest, FillersAreHarmless) {
  for (const char* instruction : {"please put the red block in the red bowl",
                                  "could you put the red block in the red bowl now",
                                  "Now, robot, kindly put the red block in the red bowl, thanks",
                                  "hey, can you just put the red block in the red bowl please?"}) {
    const auto plan = Generate(testing::BowlScene(), instruction);
    ASSERT_TRUE(plan.ok()) << instruction << ": " << plan.status();
    EXPECT_THAT(Placements(*plan), ElementsAre(Pair("block_red", "bowl_red"))) << instruction;
  }
}

TEST(RulesLanguageTest, AWordThatWouldChangeTheMeaningIsARefusalNamingIt) {
  for (const auto& [instruction, word] : std::vector<std::pair<const char*, const char*>>{
           {"put the heavy blocks in the bowls of the same colour", "\"heavy\""},
           {"put the letters that are wooden into the blue zone", "\"wooden\""},
           {"put the red block in the red bowl slowly twice", "\"twice\""},
           {"don't put the red block in the red bowl", "\"dont\""},
           {"put the red block behind the blue bowl", "\"behind\""}}) {
    const auto plan = Generate(instruction == std::string("put the letters that are wooden into the blue zone")
                                   ? testing::LetterScene()
                                   : testing::BowlScene(),
                               instruction);
    EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument) << instruction;
    EXPECT_THAT(plan.status().message(), HasSubstr(word)) << instruction;
  }
}

TEST(RulesLanguageTest, MismatchNamesWhatIsMissingWithoutADoubleArticle) {
  auto plan = Generate(testing::StackScene(), "stack all the blocks on the brown zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("the scene has no brown zone"));
  EXPECT_THAT(plan.status().message(), Not(HasSubstr("no the")));
  plan = Generate(testing::LetterScene(), "put the letter Q in the blue zone");
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("the scene has no Q letter"));
}

}  // namespace
}  // namespace exs2d::subtask
