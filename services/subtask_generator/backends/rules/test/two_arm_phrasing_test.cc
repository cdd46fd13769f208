// The rules backend on the families of issue 16: every generator phrasing of "roll-in-bowl-then-lid",
// "carry-tray-to-stand" and "fold-cloth", on the families' own ground-truth scenes, gives the family's
// ground-truth DAG (same picks and targets, the lid after its roll, the tray's two subtasks and the cloth's
// two corner folds each in one simultaneity group).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "services/subtask_generator/backends/rules/rules_backend.h"
#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::subtask {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<RulesBackend> Backend() {
  auto backend = RulesBackend::Create(RulesBackendConfig{});
  EXPECT_TRUE(backend.ok()) << backend.status();
  return *std::move(backend);
}

// "pick->target<pred pred|group": what the DAG says, independent of the subtask ids' numbering.
std::set<std::string> Shape(const std::vector<domain::Subtask>& subtasks) {
  std::map<std::string, std::string> pick_of;
  for (const domain::Subtask& s : subtasks) pick_of[s.id] = s.pick.object_id;
  std::set<std::string> out;
  for (const domain::Subtask& s : subtasks) {
    std::string line = s.pick.object_id + "->" + s.target.object_id + "<";
    for (const std::string& p : s.predecessors) line += pick_of[p] + " ";
    line += "|" + s.simultaneity_group + "|" + s.text;
    out.insert(line);
  }
  return out;
}

class TwoArmPhrasingTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TwoArmPhrasingTest, EveryGeneratorPhrasingGivesTheGroundTruthDag) {
  auto family = sim::tasks::CreateTaskFamily(GetParam());
  ASSERT_TRUE(family.ok());
  std::set<int> templates;
  auto backend = Backend();
  for (sim::tasks::Split split : {sim::tasks::Split::kTrain, sim::tasks::Split::kEval}) {
    for (int seed = 0; seed < 20; ++seed) {
      sim::tasks::GenerateOptions options;
      options.seed = seed;
      options.split = split;
      auto episode = (*family)->Generate(options);
      ASSERT_TRUE(episode.ok()) << episode.status();
      templates.insert(episode->instruction_template);
      auto plan = backend->GenerateSubtasks(EncodedImage{}, sim::tasks::DescribeScene(*episode),
                                            episode->instruction, absl::InfiniteFuture());
      ASSERT_TRUE(plan.ok()) << episode->instruction << ": " << plan.status();
      EXPECT_EQ(Shape(plan->subtasks), Shape(episode->subtasks)) << episode->instruction;
    }
  }
  EXPECT_EQ(templates.size(), 4u);
}

INSTANTIATE_TEST_SUITE_P(Families, TwoArmPhrasingTest,
                         ::testing::Values("roll-in-bowl-then-lid", "carry-tray-to-stand", "fold-cloth"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

sim::tasks::Episode Episode(const std::string& family_name, int seed) {
  auto family = sim::tasks::CreateTaskFamily(family_name);
  EXPECT_TRUE(family.ok());
  sim::tasks::GenerateOptions options;
  options.seed = seed;
  return *(*family)->Generate(options);
}

TEST(TwoArmPhrasingTest, TheIssuesPhrasingParsesAndAWordNotUnderstoodIsRefusedByName) {
  const sim::tasks::Episode episode = Episode("roll-in-bowl-then-lid", 3);
  const domain::SceneDescription scene = sim::tasks::DescribeScene(episode);
  auto backend = Backend();
  auto plan = backend->GenerateSubtasks(
      EncodedImage{}, scene, "put each roll in its bowl and cover it with its lid", absl::InfiniteFuture());
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(Shape(plan->subtasks), Shape(episode.subtasks));
  auto refused = backend->GenerateSubtasks(
      EncodedImage{}, scene, "put each roll in its bowl and juggle the lids", absl::InfiniteFuture());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("juggle"));
}

TEST(TwoArmPhrasingTest, ClosedLoopPlansOnlyWhatIsLeftAndKeepsTheLidAfterItsRoll) {
  sim::tasks::Episode episode = Episode("roll-in-bowl-then-lid", 5);
  const int sets = static_cast<int>(episode.subtasks.size()) / 2;
  // The first set's roll is already in its bowl: its lid no longer waits; the others still do.
  sim::tasks::ObjectPoseMap poses = sim::tasks::InitialPoses(episode);
  const sim::tasks::PlaceTarget& done = episode.targets[0];
  poses[done.object_id] = sim::tasks::PoseFromSe2(done.pose, done.z_m);
  auto plan = Backend()->GenerateSubtasks(EncodedImage{}, sim::tasks::DescribeScene(episode, poses),
                                          episode.instruction, absl::InfiniteFuture());
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->subtasks.size(), 2u * sets - 1);
  for (const domain::Subtask& subtask : plan->subtasks) {
    EXPECT_NE(subtask.pick.object_id, done.object_id);
    if (subtask.pick.label == "lid" && subtask.target.object_id == done.target_object_id) {
      EXPECT_TRUE(subtask.predecessors.empty()) << subtask.text;
    } else if (subtask.pick.label == "lid") {
      EXPECT_EQ(subtask.predecessors.size(), 1u) << subtask.text;
    }
  }
}

TEST(TwoArmPhrasingTest, AMissingBowlOrStandIsNamed) {
  sim::tasks::Episode episode = Episode("roll-in-bowl-then-lid", 2);
  domain::SceneDescription scene = sim::tasks::DescribeScene(episode);
  const std::string color = episode.subtasks[0].pick.color;
  scene.objects.erase(std::remove_if(scene.objects.begin(), scene.objects.end(),
                                     [&](const domain::SceneObject& o) { return o.id == "bowl_" + color; }),
                      scene.objects.end());
  auto plan = Backend()->GenerateSubtasks(EncodedImage{}, scene, episode.instruction, absl::InfiniteFuture());
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("no " + color + " bowl"));

  sim::tasks::Episode tray = Episode("carry-tray-to-stand", 2);
  domain::SceneDescription no_stand = sim::tasks::DescribeScene(tray);
  no_stand.objects.erase(no_stand.objects.begin());  // the stand comes first
  plan = Backend()->GenerateSubtasks(EncodedImage{}, no_stand, tray.instruction, absl::InfiniteFuture());
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("no stand"));
}

TEST(TwoArmPhrasingTest, AClothWordNotUnderstoodOrAMissingClothIsNamed) {
  sim::tasks::Episode episode = Episode("fold-cloth", 2);
  domain::SceneDescription scene = sim::tasks::DescribeScene(episode);
  auto backend = Backend();
  auto refused =
      backend->GenerateSubtasks(EncodedImage{}, scene, "fold the cloth into a swan", absl::InfiniteFuture());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("swan"));
  scene.objects[0].label = "lid";  // what is on the table is no cloth
  auto no_cloth =
      backend->GenerateSubtasks(EncodedImage{}, scene, "fold the cloth in half", absl::InfiniteFuture());
  EXPECT_EQ(no_cloth.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(no_cloth.status().message(), HasSubstr("no cloth"));
}

}  // namespace
}  // namespace exs2d::subtask
