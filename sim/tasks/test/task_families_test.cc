// Properties every task family must have (one suite instantiated per family): deterministic per seed, split
// colours and shapes, non-overlapping objects inside the workspace, varied instructions, a valid DAG, and a
// reward that is 0 at the start, 1 at the oracle's goal poses and partial in between. Family-specific counts
// and structure follow.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/domain/subtask.h"
#include "common/geometry/angles.h"
#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/footprint_sampler.h"
#include "sim/tasks/kit_shape_table.h"
#include "sim/tasks/letter_table.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/oracle.h"
#include "sim/tasks/palette.h"
#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::sim::tasks {
namespace {

using ::testing::HasSubstr;

constexpr int kSeeds = 40;

// Everything generation decides, printed at full precision: equal strings mean equal episodes.
std::string Fingerprint(const Episode& episode) {
  std::string out = absl::StrCat(episode.instruction, "|", episode.max_rounds, "|");
  for (const TaskObject& object : episode.objects) {
    absl::StrAppend(&out, absl::StrFormat("%s %s %s %.17g %.17g %.17g %.17g %d;", object.id, object.color,
                                          object.label, object.pose.x_m, object.pose.y_m, object.pose.yaw_rad,
                                          object.z_m, static_cast<int>(object.boxes.size())));
  }
  for (const domain::Subtask& subtask : episode.subtasks) {
    absl::StrAppend(&out, subtask.id, ":", subtask.text, "<", absl::StrJoin(subtask.predecessors, ","), ";");
  }
  for (const PlaceTarget& target : episode.targets) {
    absl::StrAppend(&out, absl::StrFormat("%.17g %.17g %.17g %.17g;", target.pose.x_m, target.pose.y_m,
                                          target.pose.yaw_rad, target.z_m));
  }
  return out;
}

// The object's boxes as rectangles in the world, at its initial pose.
std::vector<OrientedRect> WorldBoxes(const TaskObject& object) {
  std::vector<OrientedRect> rects;
  const Eigen::Rotation2Dd rotation(object.pose.yaw_rad);
  for (const GeometryBox& box : object.boxes) {
    rects.push_back({Eigen::Vector2d(object.pose.x_m, object.pose.y_m) + rotation * box.center_m.head<2>(),
                     box.half_extents_m.head<2>(), object.pose.yaw_rad + box.yaw_rad});
  }
  return rects;
}

bool BoxesOverlap(const TaskObject& a, const TaskObject& b) {
  for (const OrientedRect& box_a : WorldBoxes(a)) {
    for (const OrientedRect& box_b : WorldBoxes(b)) {
      if (RectsOverlap(box_a, box_b, 0.0)) return true;
    }
  }
  return false;
}

// Number of oracle actions done after each step of the DAG's listed order: the members of a simultaneity
// group finish together (one round), every other subtask alone.
std::vector<size_t> StepEnds(const Episode& episode) {
  std::vector<size_t> ends;
  for (size_t i = 0; i < episode.subtasks.size(); ++i) {
    const std::string& group = episode.subtasks[i].simultaneity_group;
    if (!group.empty() && i + 1 < episode.subtasks.size() &&
        episode.subtasks[i + 1].simultaneity_group == group) {
      continue;
    }
    ends.push_back(i + 1);
  }
  return ends;
}

// Final poses with the first `count` oracle actions applied to the initial scene.
ObjectPoseMap ApplyOracle(const Episode& episode, const std::vector<OracleAction>& actions, size_t count) {
  ObjectPoseMap poses = InitialPoses(episode);
  for (size_t i = 0; i < count && i < actions.size(); ++i) {
    const PlaceTarget& target = episode.targets[i];
    if (target.fold_corner >= 0) {
      // A cloth fold moves one corner node, not the cloth: it rests where the oracle releases it, one node
      // radius below the tool.
      const TaskObject* cloth = FindObject(episode, target.object_id);
      poses[ClothCornerId(cloth->id, target.fold_corner)].position_m =
          actions[i].place_position_m - Eigen::Vector3d(0.0, 0.0, cloth->cloth_node_radius_m);
      continue;
    }
    const ObjectPose3 before = poses[actions[i].object_id];
    const ObjectPose3 after = PoseFromSe2(actions[i].object_place_pose, actions[i].object_place_z_m);
    poses[actions[i].object_id] = after;
    // What rides on the moved object (a tray's payload) moves rigidly with it.
    for (const TaskObject& object : episode.objects) {
      if (object.support_id != actions[i].object_id || !object.movable) continue;
      ObjectPose3& carried = poses[object.id];
      const Eigen::Quaterniond turn = after.orientation * before.orientation.conjugate();
      carried.position_m = after.position_m + turn * (carried.position_m - before.position_m);
      carried.orientation = turn * carried.orientation;
    }
  }
  return poses;
}

class TaskFamilyTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    auto family = CreateTaskFamily(GetParam());
    ASSERT_TRUE(family.ok()) << family.status();
    family_ = std::move(family).value();
  }

  Episode Generate(uint64_t seed, Split split = Split::kTrain, Workspace workspace = kDefaultCellWorkspace) {
    GenerateOptions options;
    options.seed = seed;
    options.split = split;
    options.workspace = workspace;
    auto episode = family_->Generate(options);
    EXPECT_TRUE(episode.ok()) << episode.status();
    return episode.ok() ? *std::move(episode) : Episode();
  }

  std::unique_ptr<TaskFamily> family_;
};

TEST_P(TaskFamilyTest, SameSeedGivesTheSameEpisode) {
  for (uint64_t seed : {0u, 7u, 12345u}) {
    const Episode first = Generate(seed);
    const Episode second = Generate(seed);
    EXPECT_EQ(Fingerprint(first), Fingerprint(second)) << "seed " << seed;
    EXPECT_EQ(first.family, GetParam());
    EXPECT_EQ(first.seed, seed);
  }
}

TEST_P(TaskFamilyTest, GenerateEpisodeIsTheFamilysOwnGenerate) {
  for (Split split : {Split::kTrain, Split::kEval}) {
    const Workspace workspace = kDefaultCellWorkspace;
    absl::StatusOr<Episode> by_name = GenerateEpisode(GetParam(), {11, split, workspace});
    ASSERT_TRUE(by_name.ok()) << by_name.status();
    absl::StatusOr<Episode> direct = family_->Generate({11, split, workspace});
    ASSERT_TRUE(direct.ok()) << direct.status();
    EXPECT_EQ(Fingerprint(*by_name), Fingerprint(*direct));
  }
  EXPECT_EQ(GenerateEpisode(GetParam(), {11, Split::kTrain, Workspace{0.3, 0.2, -0.4, 0.4}}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_P(TaskFamilyTest, DifferentSeedsGiveDifferentEpisodes) {
  std::set<std::string> fingerprints;
  for (int seed = 0; seed < 10; ++seed) fingerprints.insert(Fingerprint(Generate(seed)));
  EXPECT_EQ(fingerprints.size(), 10u);
  EXPECT_NE(Fingerprint(Generate(3, Split::kTrain)), Fingerprint(Generate(3, Split::kEval)));
}

TEST_P(TaskFamilyTest, ColorsComeFromTheSplitPalette) {
  std::set<std::string> seen[2];
  for (Split split : {Split::kTrain, Split::kEval}) {
    const std::vector<std::string>& allowed = ColorsForSplit(split);
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = Generate(seed, split);
      for (const TaskObject& object : episode.objects) {
        if (object.category == domain::ObjectCategory::kKit || object.color.empty()) continue;
        EXPECT_NE(std::find(allowed.begin(), allowed.end(), object.color), allowed.end())
            << object.id << " in a " << SplitName(split) << " episode";
        seen[static_cast<int>(split)].insert(object.color);
      }
    }
  }
  // The split-specific colours do show up: yellow only in training, orange only in evaluation.
  EXPECT_EQ(seen[0].count("yellow"), 1u);
  EXPECT_EQ(seen[0].count("orange"), 0u);
  EXPECT_EQ(seen[1].count("orange"), 1u);
  EXPECT_EQ(seen[1].count("yellow"), 0u);
}

TEST_P(TaskFamilyTest, LettersAndShapesComeFromTheSplitSet) {
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      for (const TaskObject& object : Generate(seed, split).objects) {
        if (object.category == domain::ObjectCategory::kLetter) {
          ASSERT_NE(FindLetter(object.label), nullptr) << object.label;
          EXPECT_EQ(FindLetter(object.label)->split, split) << object.label;
        }
        // Lids, trays and the cloth (families g, h', h) borrow the kit-piece category (the contracts have
        // none of them); no kit shape.
        if ((object.category == domain::ObjectCategory::kKitPiece && object.label != "lid" &&
             object.label != "tray" && object.label != "cloth") ||
            object.category == domain::ObjectCategory::kKitHole) {
          ASSERT_NE(FindKitShape(object.label), nullptr) << object.label;
          EXPECT_EQ(FindKitShape(object.label)->split, split) << object.label;
        }
      }
    }
  }
}

TEST_P(TaskFamilyTest, ObjectsLieInsideTheWorkspaceWithoutOverlapping) {
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = Generate(seed, split);
      std::set<std::string> ids;
      for (const TaskObject& object : episode.objects) {
        EXPECT_TRUE(ids.insert(object.id).second) << "duplicate id " << object.id;
        const OrientedRect rect = PlaceFootprint(FootprintOf(object.boxes), object.pose);
        EXPECT_TRUE(RectInside(rect, episode.workspace, 0.0)) << object.id << " seed " << seed;
      }
      for (size_t i = 0; i < episode.objects.size(); ++i) {
        for (size_t j = i + 1; j < episode.objects.size(); ++j) {
          const TaskObject& a = episode.objects[i];
          const TaskObject& b = episode.objects[j];
          // Kit holes lie on the kit: only things on the same support may not touch. Objects on the table
          // are sampled with clear bounding rectangles; holes, at fixed kit positions, with clear boxes.
          if (a.support_id != b.support_id) continue;
          if (a.support_id.empty()) {
            EXPECT_FALSE(RectsOverlap(PlaceFootprint(FootprintOf(a.boxes), a.pose),
                                      PlaceFootprint(FootprintOf(b.boxes), b.pose), 0.0))
                << a.id << " overlaps " << b.id << " seed " << seed;
          }
          EXPECT_FALSE(BoxesOverlap(a, b)) << a.id << " overlaps " << b.id << " seed " << seed;
        }
      }
    }
  }
}

TEST_P(TaskFamilyTest, InstructionsUseAtLeastThreePhrasings) {
  std::set<int> templates;
  std::set<std::string> texts;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Episode episode = Generate(seed);
    EXPECT_FALSE(episode.instruction.empty());
    templates.insert(episode.instruction_template);
    texts.insert(episode.instruction);
  }
  EXPECT_GE(templates.size(), 3u);
  EXPECT_GE(texts.size(), 3u);
}

TEST_P(TaskFamilyTest, SubtaskDagIsValidAndMatchesTheTargets) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Episode episode = Generate(seed);
    ASSERT_TRUE(domain::ValidateSubtaskDag(episode.subtasks).ok())
        << domain::ValidateSubtaskDag(episode.subtasks);
    ASSERT_EQ(episode.targets.size(), episode.subtasks.size());
    ASSERT_FALSE(episode.subtasks.empty());
    EXPECT_EQ(episode.max_rounds, static_cast<int>(episode.subtasks.size()) + 2);
    for (size_t i = 0; i < episode.subtasks.size(); ++i) {
      const domain::Subtask& subtask = episode.subtasks[i];
      EXPECT_EQ(subtask.id, absl::StrCat("s", i + 1));
      EXPECT_EQ(episode.targets[i].subtask_id, subtask.id);
      EXPECT_EQ(episode.targets[i].object_id, subtask.pick.object_id);
      EXPECT_EQ(episode.targets[i].target_object_id, subtask.target.object_id);
      const TaskObject* pick = FindObject(episode, subtask.pick.object_id);
      const TaskObject* target = FindObject(episode, subtask.target.object_id);
      ASSERT_NE(pick, nullptr);
      ASSERT_NE(target, nullptr);
      EXPECT_TRUE(pick->movable) << subtask.text;
      EXPECT_EQ(subtask.pick.category, pick->category);
      EXPECT_EQ(subtask.pick.color, pick->color);
      EXPECT_THAT(subtask.text, HasSubstr(pick->description));
      EXPECT_THAT(subtask.text, HasSubstr(target->description));
    }
  }
}

TEST_P(TaskFamilyTest, RewardIsZeroAtTheStartAndOneAtTheOracleGoalPoses) {
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = Generate(seed, split);
      auto start = family_->Evaluate(episode, InitialPoses(episode));
      ASSERT_TRUE(start.ok()) << start.status();
      EXPECT_DOUBLE_EQ(start->reward, 0.0) << "seed " << seed;
      EXPECT_FALSE(start->success);

      auto actions = OracleActions(episode);
      ASSERT_TRUE(actions.ok()) << actions.status();
      auto done = family_->Evaluate(episode, ApplyOracle(episode, *actions, actions->size()));
      ASSERT_TRUE(done.ok()) << done.status();
      EXPECT_NEAR(done->reward, 1.0, 1e-9) << "seed " << seed << " " << SplitName(split);
      EXPECT_TRUE(done->success);
      for (const ObjectGoalResult& result : done->details) {
        EXPECT_TRUE(result.satisfied) << result.object_id << ": " << result.reason;
      }
    }
  }
}

TEST_P(TaskFamilyTest, RewardGivesPartialCreditPerCompletedSubtask) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Episode episode = Generate(seed);
    auto actions = OracleActions(episode);
    ASSERT_TRUE(actions.ok());
    const size_t total = actions->size();
    const std::vector<size_t> steps = StepEnds(episode);
    if (steps.size() < 2) continue;
    double previous = 0.0;
    for (size_t done : steps) {
      if (done == total) break;
      auto evaluation = EvaluateEpisode(episode, ApplyOracle(episode, *actions, done));
      ASSERT_TRUE(evaluation.ok());
      EXPECT_GT(evaluation->reward, previous) << "seed " << seed << " after " << done;
      EXPECT_LT(evaluation->reward, 1.0);
      EXPECT_FALSE(evaluation->success);
      previous = evaluation->reward;
    }
  }
}

TEST_P(TaskFamilyTest, OraclePlacementsDoNotOverlapEachOther) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Episode episode = Generate(seed);
    auto actions = OracleActions(episode);
    ASSERT_TRUE(actions.ok());
    for (size_t i = 0; i < actions->size(); ++i) {
      for (size_t j = i + 1; j < actions->size(); ++j) {
        const OracleAction& a = (*actions)[i];
        const OracleAction& b = (*actions)[j];
        if (a.object_id == b.object_id) continue;  // Two arms placing one object together (a tray).
        if (std::abs(a.object_place_z_m - b.object_place_z_m) > 1e-6) continue;  // Stacked: different levels.
        EXPECT_FALSE(RectsOverlap(
            PlaceFootprint(FootprintOf(FindObject(episode, a.object_id)->boxes), a.object_place_pose),
            PlaceFootprint(FootprintOf(FindObject(episode, b.object_id)->boxes), b.object_place_pose), 0.0))
            << a.object_id << " and " << b.object_id << " seed " << seed;
      }
    }
  }
}

TEST_P(TaskFamilyTest, OraclePicksOnTheObjectTopAndPlacesTheSameGraspPoint) {
  const Episode episode = Generate(11);
  auto actions = OracleActions(episode);
  ASSERT_TRUE(actions.ok());
  for (const OracleAction& action : *actions) {
    const TaskObject* object = FindObject(episode, action.object_id);
    EXPECT_NEAR(action.pick_position_m.z(), object->z_m + object->height_m, 1e-9);
    EXPECT_NEAR(action.place_position_m.z(), action.object_place_z_m + object->height_m, 1e-9);
    // The grasp point is on material: in the object frame it lies inside one of the boxes' footprints.
    const Eigen::Vector2d grasp = object->grasp_point_m;
    bool on_material = false;
    for (const GeometryBox& box : object->boxes) {
      const OrientedRect rect{box.center_m.head<2>(), box.half_extents_m.head<2>(), box.yaw_rad};
      on_material |= RectsOverlap(rect, OrientedRect{grasp, {0, 0}, 0}, 0.0);
    }
    EXPECT_TRUE(on_material) << action.object_id;
    // Tool yaw follows the object, and the grasp point keeps its offset through the rotation.
    const Eigen::Vector2d pick_offset =
        action.pick_position_m.head<2>() - Eigen::Vector2d(object->pose.x_m, object->pose.y_m);
    const Eigen::Vector2d place_offset =
        action.place_position_m.head<2>() -
        Eigen::Vector2d(action.object_place_pose.x_m, action.object_place_pose.y_m);
    EXPECT_NEAR(pick_offset.norm(), place_offset.norm(), 1e-9);
    EXPECT_NEAR(action.place_yaw_rad, action.object_place_pose.yaw_rad, 1e-12);
  }
}

TEST_P(TaskFamilyTest, SceneDescriptionListsEveryObject) {
  const Episode episode = Generate(5);
  const domain::SceneDescription scene = DescribeScene(episode);
  ASSERT_EQ(scene.objects.size(), episode.objects.size());
  for (size_t i = 0; i < episode.objects.size(); ++i) {
    const TaskObject& object = episode.objects[i];
    EXPECT_EQ(scene.objects[i].id, object.id);
    EXPECT_EQ(scene.objects[i].category, object.category);
    EXPECT_EQ(scene.objects[i].color, object.color);
    EXPECT_EQ(scene.objects[i].label, object.label);
    EXPECT_NEAR(scene.objects[i].top_height_m, object.z_m + object.height_m, 1e-12);
    EXPECT_GT(scene.objects[i].size_x_m, 0.0);
    EXPECT_THAT(scene.text, HasSubstr(object.description));
  }
  // A moved object is described where it is now.
  const TaskObject& moved = *std::find_if(episode.objects.begin(), episode.objects.end(),
                                          [](const TaskObject& o) { return o.movable; });
  ObjectPoseMap poses;
  poses[moved.id] = PoseFromSe2({0.3, 0.1, 0.0}, 0.0);
  const domain::SceneDescription after = DescribeScene(episode, poses);
  for (const domain::SceneObject& object : after.objects) {
    if (object.id == moved.id) {
      EXPECT_NEAR(object.pose.y_m, 0.1, 0.01);
    }
  }
}

TEST_P(TaskFamilyTest, BadWorkspaceIsInvalidArgumentNamingTheField) {
  GenerateOptions options;
  options.workspace.x_max_m = options.workspace.x_min_m;
  auto episode = family_->Generate(options);
  ASSERT_EQ(episode.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(episode.status().message(), HasSubstr("workspace.x_max_m"));

  options.workspace = Workspace{0.0, 0.1, 0.0, 0.1};
  episode = family_->Generate(options);
  ASSERT_EQ(episode.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(episode.status().message(), HasSubstr("cannot hold"));

  options.workspace = Workspace{0.0, std::nan(""), 0.0, 0.1};
  EXPECT_EQ(family_->Generate(options).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_P(TaskFamilyTest, EvaluateRejectsForeignEpisodesAndMissingPoses) {
  Episode episode = Generate(2);
  ObjectPoseMap poses = InitialPoses(episode);
  const std::string movable_id = episode.subtasks.front().pick.object_id;
  poses.erase(movable_id);
  auto evaluation = family_->Evaluate(episode, poses);
  ASSERT_EQ(evaluation.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(evaluation.status().message(), HasSubstr(movable_id));

  poses = InitialPoses(episode);
  poses[movable_id].position_m.x() = std::nan("");
  EXPECT_EQ(family_->Evaluate(episode, poses).status().code(), absl::StatusCode::kInvalidArgument);

  episode.family = "other-family";
  EXPECT_EQ(family_->Evaluate(episode, InitialPoses(episode)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_P(TaskFamilyTest, DefaultWorkspaceRarelyNeedsReducedCounts) {
  int reduced = 0;
  for (int seed = 0; seed < 100; ++seed) reduced += Generate(seed).notes.empty() ? 0 : 1;
  // Measured 0 for every family at the time of writing; a few percent would still be acceptable.
  EXPECT_LE(reduced, 5) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(AllFamilies, TaskFamilyTest, ::testing::ValuesIn(AllTaskFamilyNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// ---- Family-specific structure.

Episode GenerateFamily(absl::string_view name, uint64_t seed, Split split = Split::kTrain) {
  auto family = CreateTaskFamily(name);
  EXPECT_TRUE(family.ok());
  GenerateOptions options;
  options.seed = seed;
  options.split = split;
  auto episode = (*family)->Generate(options);
  EXPECT_TRUE(episode.ok()) << episode.status();
  return *std::move(episode);
}

int CountCategory(const Episode& episode, domain::ObjectCategory category) {
  return static_cast<int>(std::count_if(episode.objects.begin(), episode.objects.end(),
                                        [category](const TaskObject& o) { return o.category == category; }));
}

TEST(RegistryTest, UnknownFamilyIsNotFoundListingTheKnownOnes) {
  auto family = CreateTaskFamily("juggle-balls");
  ASSERT_EQ(family.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(family.status().message(), HasSubstr("assemble-kit"));
  EXPECT_THAT(TaskFamilyNames(), ::testing::ElementsAre("stack-blocks-in-zone", "blocks-in-bowls",
                                                        "symmetric-letters", "assemble-kit"));
  EXPECT_THAT(AllTaskFamilyNames(), ::testing::Contains("roll-in-bowl-then-lid"));
  EXPECT_THAT(CreateTaskFamily("roll-in-bowl-then-lid").status().code(), absl::StatusCode::kOk);
  EXPECT_EQ(GenerateEpisode("juggle-balls", {}).status().code(), absl::StatusCode::kNotFound);
}

TEST(RollInBowlThenLidTest, EachSetHasABowlARollAndALidAndTheLidWaitsForItsRoll) {
  std::set<int> counts;
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = GenerateFamily("roll-in-bowl-then-lid", seed, split);
      const int sets = CountCategory(episode, domain::ObjectCategory::kBowl);
      counts.insert(sets);
      ASSERT_GE(sets, 2);
      ASSERT_LE(sets, 3);
      ASSERT_EQ(episode.objects.size(), 3u * sets);
      ASSERT_EQ(episode.subtasks.size(), 2u * sets);
      for (int i = 0; i < sets; ++i) {
        const domain::Subtask& roll = episode.subtasks[i];
        const domain::Subtask& lid = episode.subtasks[sets + i];
        EXPECT_EQ(roll.pick.label, "roll");
        EXPECT_TRUE(roll.predecessors.empty());
        EXPECT_EQ(lid.pick.label, "lid");
        EXPECT_EQ(lid.pick.color, roll.pick.color);
        EXPECT_EQ(lid.target.object_id, roll.target.object_id);
        EXPECT_THAT(lid.predecessors, ::testing::ElementsAre(roll.id));
        EXPECT_EQ(roll.target.color, roll.pick.color);
        EXPECT_EQ(lid.text,
                  absl::StrCat("cover the ", roll.pick.color, " bowl with the ", roll.pick.color, " lid"));
      }
      auto levels = domain::ComputeLevels(episode.subtasks);
      ASSERT_TRUE(levels.ok());
      EXPECT_EQ(levels->size(), 2u);
    }
  }
  EXPECT_EQ(counts, (std::set<int>{2, 3}));
}

// The reward reads the order from the final state: roll in and lid on earns the set, roll in alone half,
// and a lid on an empty bowl nothing; a lid tilted or resting above the rim is not on.
TEST(RollInBowlThenLidTest, RewardCreditsEachSetByWhatItsFinalStateShows) {
  const Episode episode = GenerateFamily("roll-in-bowl-then-lid", 3);
  const int sets = CountCategory(episode, domain::ObjectCategory::kBowl);
  auto actions = OracleActions(episode);
  ASSERT_TRUE(actions.ok());
  const OracleAction& roll = (*actions)[0];
  const OracleAction& lid = (*actions)[sets];
  ObjectPoseMap poses = InitialPoses(episode);
  auto reward = [&]() {
    auto evaluation = EvaluateEpisode(episode, poses);
    EXPECT_TRUE(evaluation.ok()) << evaluation.status();
    return evaluation.ok() ? evaluation->reward : -1.0;
  };
  // Lid on the empty bowl: covered first, no credit.
  poses[lid.object_id] = PoseFromSe2(lid.object_place_pose, lid.object_place_z_m);
  EXPECT_DOUBLE_EQ(reward(), 0.0);
  // Roll alone: half of the set.
  poses = InitialPoses(episode);
  poses[roll.object_id] = PoseFromSe2(roll.object_place_pose, roll.object_place_z_m);
  EXPECT_NEAR(reward(), 0.5 / sets, 1e-12);
  // Roll in and lid on: the whole set.
  poses[lid.object_id] = PoseFromSe2(lid.object_place_pose, lid.object_place_z_m);
  EXPECT_NEAR(reward(), 1.0 / sets, 1e-12);
  // The lid tilted by 8 degrees (it slid into the bowl on one side) is not on.
  ObjectPose3 tilted = PoseFromSe2(lid.object_place_pose, lid.object_place_z_m);
  tilted.orientation = tilted.orientation * Eigen::AngleAxisd(8.0 * M_PI / 180.0, Eigen::Vector3d::UnitX());
  poses[lid.object_id] = tilted;
  EXPECT_NEAR(reward(), 0.5 / sets, 1e-12);
  // Resting 1 cm above the rim (on something in the bowl) it is not on either.
  poses[lid.object_id] = PoseFromSe2(lid.object_place_pose, lid.object_place_z_m + 0.01);
  EXPECT_NEAR(reward(), 0.5 / sets, 1e-12);
  // 3 cm off the bowl's centre it is not on.
  domain::Se2Pose off = lid.object_place_pose;
  off.x_m += 0.03;
  poses[lid.object_id] = PoseFromSe2(off, lid.object_place_z_m);
  EXPECT_NEAR(reward(), 0.5 / sets, 1e-12);
  // A roll lying on top of its lid is not in the bowl.
  poses[lid.object_id] = PoseFromSe2(lid.object_place_pose, lid.object_place_z_m);
  poses[roll.object_id] = PoseFromSe2(roll.object_place_pose, lid.object_place_z_m + 0.006);
  EXPECT_DOUBLE_EQ(reward(), 0.0);
}

TEST(StackBlocksInZoneTest, ThreeToFiveBlocksChainedFromTheZone) {
  std::set<int> counts;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Episode episode = GenerateFamily("stack-blocks-in-zone", seed);
    const int blocks = CountCategory(episode, domain::ObjectCategory::kBlock);
    counts.insert(blocks);
    EXPECT_EQ(CountCategory(episode, domain::ObjectCategory::kZone), 1);
    ASSERT_EQ(static_cast<int>(episode.subtasks.size()), blocks);
    EXPECT_EQ(episode.subtasks[0].target.category, domain::ObjectCategory::kZone);
    EXPECT_TRUE(episode.subtasks[0].predecessors.empty());
    for (int i = 1; i < blocks; ++i) {
      EXPECT_THAT(episode.subtasks[i].predecessors, ::testing::ElementsAre(episode.subtasks[i - 1].id));
      EXPECT_EQ(episode.subtasks[i].target.object_id, episode.subtasks[i - 1].pick.object_id);
      EXPECT_NEAR(episode.targets[i].z_m, 0.04 * i, 1e-12);
    }
    auto levels = domain::ComputeLevels(episode.subtasks);
    ASSERT_TRUE(levels.ok());
    EXPECT_EQ(static_cast<int>(levels->size()), blocks);
  }
  EXPECT_EQ(counts, (std::set<int>{3, 4, 5}));
}

TEST(StackBlocksInZoneTest, ClosedLoopOracleStacksOnWhereTheLowerBlockReallyIs) {
  const Episode episode = GenerateFamily("stack-blocks-in-zone", 4);
  const TaskObject* first = FindObject(episode, episode.subtasks[0].pick.object_id);
  ObjectPoseMap poses = InitialPoses(episode);
  poses[first->id] = PoseFromSe2({0.30, 0.05, 0.3}, 0.0);  // Landed off-centre and turned.
  auto action = OracleActionFor(episode, "s2", poses);
  ASSERT_TRUE(action.ok()) << action.status();
  EXPECT_NEAR(action->object_place_pose.x_m, 0.30, 1e-12);
  EXPECT_NEAR(action->object_place_pose.y_m, 0.05, 1e-12);
  EXPECT_NEAR(action->object_place_z_m, 0.04, 1e-12);
  EXPECT_NEAR(geometry::YawDistance(action->object_place_pose.yaw_rad, 0.3, M_PI / 2.0), 0.0, 1e-9);
  EXPECT_EQ(OracleActionFor(episode, "s99", poses).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(BlocksInBowlsTest, CountsAndColoursFollowLoHoRavens) {
  std::set<int> bowl_counts;
  int distractors_seen = 0;
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = GenerateFamily("blocks-in-bowls", seed, split);
      const int blocks = CountCategory(episode, domain::ObjectCategory::kBlock);
      const int bowls = CountCategory(episode, domain::ObjectCategory::kBowl);
      const int targets = static_cast<int>(episode.subtasks.size());
      EXPECT_GE(targets, 5);
      EXPECT_LE(targets, 7);
      EXPECT_LE((blocks - targets) + (bowls - targets), 6 + 2) << "at most 6 distractors and 2 spare bowls";
      std::set<std::string> block_colors;
      std::set<std::string> bowl_colors;
      for (const TaskObject& object : episode.objects) {
        if (object.category == domain::ObjectCategory::kBlock) block_colors.insert(object.color);
        if (object.category == domain::ObjectCategory::kBowl) {
          bowl_colors.insert(object.color);
          EXPECT_FALSE(object.movable);
        }
      }
      EXPECT_EQ(static_cast<int>(block_colors.size()), blocks) << "block colours are distinct";
      EXPECT_EQ(static_cast<int>(bowl_colors.size()), bowls) << "bowl colours are distinct";
      int matched = 0;
      for (const std::string& color : block_colors) matched += bowl_colors.count(color);
      EXPECT_EQ(matched, targets) << "exactly the subtask blocks have a bowl of their colour";
      for (const domain::Subtask& subtask : episode.subtasks) {
        EXPECT_EQ(subtask.pick.color, subtask.target.color);
        EXPECT_TRUE(subtask.predecessors.empty());
      }
      distractors_seen += blocks - targets;
      bowl_counts.insert(bowls);
    }
  }
  EXPECT_GT(distractors_seen, 0);
  EXPECT_GE(*bowl_counts.begin(), 5);
}

TEST(SymmetricLettersTest, FourToSixLettersWithBothKindsAndTheSymmetricOnesAsTargets) {
  std::set<int> counts;
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = GenerateFamily("symmetric-letters", seed, split);
      const int letters = CountCategory(episode, domain::ObjectCategory::kLetter);
      counts.insert(letters);
      EXPECT_EQ(CountCategory(episode, domain::ObjectCategory::kZone), 1);
      int symmetric = 0;
      for (const TaskObject& object : episode.objects) {
        if (object.category == domain::ObjectCategory::kLetter) {
          symmetric += FindLetter(object.label)->horizontal_axis_symmetric ? 1 : 0;
        }
      }
      EXPECT_GE(symmetric, 1);
      EXPECT_LT(symmetric, letters);
      ASSERT_EQ(static_cast<int>(episode.subtasks.size()), symmetric);
      for (const domain::Subtask& subtask : episode.subtasks) {
        EXPECT_TRUE(FindLetter(subtask.pick.label)->horizontal_axis_symmetric) << subtask.text;
        EXPECT_EQ(subtask.target.category, domain::ObjectCategory::kZone);
      }
    }
  }
  EXPECT_EQ(*counts.begin(), 4);
  EXPECT_EQ(*counts.rbegin(), 6);
}

TEST(AssembleKitTest, KitWithFiveHolesAndFivePiecesOfMatchingShapes) {
  bool saw_location_word = false;
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = GenerateFamily("assemble-kit", seed, split);
      EXPECT_EQ(CountCategory(episode, domain::ObjectCategory::kKit), 1);
      EXPECT_EQ(CountCategory(episode, domain::ObjectCategory::kKitHole), 5);
      EXPECT_EQ(CountCategory(episode, domain::ObjectCategory::kKitPiece), 5);
      const TaskObject* kit = FindObject(episode, "kit");
      ASSERT_NE(kit, nullptr);
      const OrientedRect kit_rect = PlaceFootprint(FootprintOf(kit->boxes), kit->pose);
      std::set<std::string> descriptions;
      for (const TaskObject& object : episode.objects) {
        if (object.category != domain::ObjectCategory::kKitHole) continue;
        EXPECT_EQ(object.support_id, "kit");
        EXPECT_NEAR(object.z_m, 0.005, 1e-12);
        EXPECT_TRUE(descriptions.insert(object.description).second) << "ambiguous " << object.description;
        for (const OrientedRect& box : WorldBoxes(object)) {
          for (const Eigen::Vector2d& corner : RectCorners(box)) {
            EXPECT_TRUE(RectsOverlap(OrientedRect{corner, {0, 0}, 0}, kit_rect, 0.0))
                << object.id << " leaves the kit plate";
          }
        }
        saw_location_word |= object.description.find(' ') != object.description.rfind(' ');
      }
      for (const domain::Subtask& subtask : episode.subtasks) {
        EXPECT_EQ(subtask.pick.label, subtask.target.label);
        EXPECT_EQ(subtask.target.category, domain::ObjectCategory::kKitHole);
      }
    }
  }
  EXPECT_TRUE(saw_location_word) << "no duplicate shapes in 80 episodes";
}

}  // namespace
}  // namespace exs2d::sim::tasks

namespace exs2d::sim::tasks {
namespace {

TEST(CarryTrayToStandTest, TwoSimultaneousSubtasksHoldTheTrayByItsLeftAndRightHandles) {
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = GenerateFamily("carry-tray-to-stand", seed, split);
      ASSERT_EQ(episode.subtasks.size(), 2u);
      auto actions = OracleActions(episode);
      ASSERT_TRUE(actions.ok());
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(episode.subtasks[i].simultaneity_group, "carry_tray");
        EXPECT_TRUE(episode.subtasks[i].predecessors.empty());
        EXPECT_EQ(episode.subtasks[i].pick.object_id, "tray");
        EXPECT_EQ(episode.subtasks[i].target.object_id, "stand");
      }
      EXPECT_THAT(episode.subtasks[0].text, HasSubstr("left handle"));
      EXPECT_THAT(episode.subtasks[1].text, HasSubstr("right handle"));
      // Left is +y: the left handle's grasp is on the left at the pick and at the place, 0.30 m apart.
      EXPECT_GT((*actions)[0].pick_position_m.y(), (*actions)[1].pick_position_m.y() + 0.25);
      EXPECT_GT((*actions)[0].place_position_m.y(), (*actions)[1].place_position_m.y() + 0.25);
      EXPECT_NEAR(((*actions)[0].pick_position_m - (*actions)[1].pick_position_m).norm(), 0.30, 1e-9);
      EXPECT_NEAR(((*actions)[0].place_position_m - (*actions)[1].place_position_m).norm(), 0.30, 1e-9);
      EXPECT_TRUE(FindObject(episode, "tray")->suction_pivots);
      EXPECT_EQ(FindObject(episode, episode.goals[0].carried_ids[0])->support_id, "tray");
    }
  }
}

// Both ends on the stand with the block aboard: 1; the block fallen off: half; one end on the stand: a half
// or a quarter; the tray turned by half a turn still sits on the stand.
TEST(CarryTrayToStandTest, RewardCountsTheEndsOnTheStandAndHalvesItWithoutThePayload) {
  const Episode episode = GenerateFamily("carry-tray-to-stand", 4);
  const std::string payload = episode.goals[0].carried_ids[0];
  const TaskObject* stand = FindObject(episode, "stand");
  auto reward = [&](const ObjectPoseMap& poses) {
    auto evaluation = EvaluateEpisode(episode, poses);
    EXPECT_TRUE(evaluation.ok()) << evaluation.status();
    return evaluation.ok() ? evaluation->reward : -1.0;
  };
  ObjectPoseMap poses = InitialPoses(episode);
  const ObjectPose3 on_stand = PoseFromSe2(stand->pose, kStandHeightM);
  poses["tray"] = on_stand;
  ObjectPose3 aboard = on_stand;
  aboard.position_m.z() += kTrayPlateThicknessM;
  poses[payload] = aboard;
  EXPECT_NEAR(reward(poses), 1.0, 1e-12);
  // Turned by half a turn: the ends swap seats.
  domain::Se2Pose turned = stand->pose;
  turned.yaw_rad += M_PI;
  poses["tray"] = PoseFromSe2(turned, kStandHeightM);
  EXPECT_NEAR(reward(poses), 1.0, 1e-12);
  // The block slid to the end of the tray (5 cm from its centre): half.
  ObjectPose3 slid = aboard;
  slid.position_m += on_stand.orientation * Eigen::Vector3d(0.05, 0, 0);
  poses[payload] = slid;
  EXPECT_NEAR(reward(poses), 0.5, 1e-12);
  // The block slid off onto the table: half.
  poses["tray"] = on_stand;
  poses[payload] = PoseFromSe2({stand->pose.x_m - 0.1, stand->pose.y_m, 0.0}, 0.0);
  EXPECT_NEAR(reward(poses), 0.5, 1e-12);
  // One end on its pedestal, the other on the table (tilted): a quarter without the block.
  ObjectPose3 tilted = on_stand;
  const double tilt = std::asin(kStandHeightM / (2 * kTrayHandleOffsetM));
  tilted.orientation = on_stand.orientation * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY());
  tilted.position_m = on_stand.position_m + on_stand.orientation * Eigen::Vector3d(kTrayHandleOffsetM, 0, 0) -
                      tilted.orientation * Eigen::Vector3d(kTrayHandleOffsetM, 0, 0);
  poses["tray"] = tilted;
  EXPECT_NEAR(reward(poses), 0.25, 1e-12);
  // 3 cm off along the stand: neither end is on.
  ObjectPose3 shifted = on_stand;
  shifted.position_m += on_stand.orientation * Eigen::Vector3d(0.03, 0, 0);
  poses["tray"] = shifted;
  EXPECT_DOUBLE_EQ(reward(poses), 0.0);
}

TEST(FoldClothTest, TwoSimultaneousSubtasksLayTheNearCornersOnTheFarCorners) {
  for (Split split : {Split::kTrain, Split::kEval}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Episode episode = GenerateFamily("fold-cloth", seed, split);
      ASSERT_EQ(episode.objects.size(), 1u);
      const TaskObject& cloth = episode.objects[0];
      EXPECT_EQ(cloth.label, "cloth");
      EXPECT_EQ(cloth.cloth_count, kClothCount);
      EXPECT_GT(cloth.cloth_count, 0);
      ASSERT_EQ(episode.subtasks.size(), 2u);
      auto actions = OracleActions(episode);
      ASSERT_TRUE(actions.ok());
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(episode.subtasks[i].simultaneity_group, "fold_cloth");
        EXPECT_TRUE(episode.subtasks[i].predecessors.empty());
        EXPECT_EQ(episode.subtasks[i].pick.object_id, cloth.id);
        // The near corner (low x) goes onto the far corner on its own side, 0.22 m farther out.
        const OracleAction& a = (*actions)[i];
        const Eigen::Vector2d travel = (a.place_position_m - a.pick_position_m).head<2>();
        EXPECT_NEAR(travel.norm(), 0.22, 1e-9);
        EXPECT_GT(travel.x(), 0.21);
        EXPECT_NEAR(a.place_position_m.z() - a.pick_position_m.z(), 2 * kClothNodeRadiusM, 1e-9);
      }
      EXPECT_THAT(episode.subtasks[0].text, HasSubstr("near left corner"));
      EXPECT_THAT(episode.subtasks[0].text, HasSubstr("far left corner"));
      EXPECT_THAT(episode.subtasks[1].text, HasSubstr("near right corner"));
      // Left is +y; the two grasps are the cloth's near edge apart, and so are the two releases.
      EXPECT_GT((*actions)[0].pick_position_m.y(), (*actions)[1].pick_position_m.y() + 0.2);
      EXPECT_NEAR(((*actions)[0].pick_position_m - (*actions)[1].pick_position_m).norm(), 0.22, 1e-9);
      EXPECT_NEAR(((*actions)[0].place_position_m - (*actions)[1].place_position_m).norm(), 0.22, 1e-9);
    }
  }
}

// Both near corners on the far ones: 1; one of them: half; a fold that stops halfway: part; the cloth moved
// rigidly (dragged, not folded): 0; corner nodes reported by a simulator override the flat cloth.
TEST(FoldClothTest, RewardIsPartialCreditFromTheTwoCornerDistances) {
  const Episode episode = GenerateFamily("fold-cloth", 3);
  const TaskObject& cloth = episode.objects[0];
  auto reward = [&](const ObjectPoseMap& poses) {
    auto evaluation = EvaluateEpisode(episode, poses);
    EXPECT_TRUE(evaluation.ok()) << evaluation.status();
    return evaluation.ok() ? evaluation->reward : -1.0;
  };
  ObjectPoseMap poses = InitialPoses(episode);
  EXPECT_DOUBLE_EQ(reward(poses), 0.0);
  auto corner = [&](int k) {
    auto position = ClothCornerPosition(cloth, k, InitialPoses(episode));
    EXPECT_TRUE(position.ok());
    return *position;
  };
  const Eigen::Vector3d up(0, 0, 2 * kClothNodeRadiusM);
  poses[ClothCornerId(cloth.id, 1)].position_m = corner(3) + up;
  EXPECT_NEAR(reward(poses), 0.5, 1e-12);
  poses[ClothCornerId(cloth.id, 0)].position_m = corner(2) + up;
  EXPECT_NEAR(reward(poses), 1.0, 1e-12);
  // 2.5 cm short of the far corner: the pair earns (0.22 - d) / 0.20 of its half.
  const Eigen::Vector3d short_of = corner(2) + Eigen::Vector3d(-0.025, 0, 0);
  poses[ClothCornerId(cloth.id, 0)].position_m = short_of;
  const double d = (short_of - corner(2)).norm();
  EXPECT_NEAR(reward(poses), 0.5 + 0.5 * (0.22 - d) / 0.20, 1e-9);
  // The far corners carried along (the cloth dragged, not folded): no credit for that pair.
  poses[ClothCornerId(cloth.id, 2)].position_m = short_of + Eigen::Vector3d(0.22, 0, 0);
  EXPECT_NEAR(reward(poses), 0.5, 1e-3);
  // A non-finite corner is bad input naming it.
  poses[ClothCornerId(cloth.id, 3)].position_m.x() = std::nan("");
  auto bad = EvaluateEpisode(episode, poses);
  ASSERT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr(ClothCornerId(cloth.id, 3)));
}

}  // namespace
}  // namespace exs2d::sim::tasks
