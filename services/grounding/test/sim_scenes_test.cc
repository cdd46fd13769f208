// Classical grounding on MuJoCo renders of the task families (the arm gateway's simulation library, the
// cell camera the gateway serves): one regression per defect class found by exs2d_grounding_sim_bench.
// Each test resets a known (family, seed, split) scene, renders it and asserts the grounding answer against
// the simulator's ground truth.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/cell/cell_config.h"
#include "common/domain/subtask.h"
#include "common/geometry/angles.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/classical/gripper_grasp.h"
#include "services/grounding/test/sim_grounding_scorer.h"
#include "services/grounding/test/sim_scene.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::grounding {
namespace {

namespace tasks = ::exs2d::sim::tasks;
using domain::ObjectCategory;

class SimScenesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto scene = testing::SimScene::Create();
    ASSERT_TRUE(scene.ok()) << scene.status();
    scene_ = std::move(*scene);
    auto grounder = ClassicalGrounder::Create();
    ASSERT_TRUE(grounder.ok()) << grounder.status();
    grounder_ = std::move(*grounder);
  }

  // Grounds one subtask of the current scene (ids cleared: grounding works from pixels) and scores it.
  testing::SubtaskScore GroundOne(const tasks::Episode& episode, size_t i, std::string* error) {
    auto obs = scene_->Capture();
    if (!obs.ok()) {
      *error = obs.status().ToString();
      return {};
    }
    GroundSubtaskRequest request;
    request.observation = *obs;
    request.workspace = scene_->workspace();
    request.subtask = episode.subtasks[i];
    request.subtask.pick.object_id.clear();
    request.subtask.target.object_id.clear();
    request.instruction = episode.instruction;
    auto result = grounder_->GroundSubtask(request);
    if (!result.ok()) {
      *error = result.status().ToString();
      return {};
    }
    testing::SubtaskScore score = testing::ScoreGrounding(episode, scene_->Poses(), episode.targets[i], *result);
    *error = score.reason;
    return score;
  }

  // Grounds every subtask of the episode in DAG order on fresh renders; after each one the object is moved
  // where the answer put it (to its true target when the answer was wrong). Returns the failures as text.
  std::vector<std::string> GroundEpisode(const std::string& family, int seed, tasks::Split split) {
    std::vector<std::string> failures;
    auto episode = scene_->Reset(family, seed, split);
    if (!episode.ok()) return {episode.status().ToString()};
    auto levels = domain::ComputeLevels(episode->subtasks);
    if (!levels.ok()) return {levels.status().ToString()};
    for (const auto& level : *levels) {
      for (const std::string& id : level) {
        size_t i = 0;
        while (episode->subtasks[i].id != id) ++i;
        const tasks::PlaceTarget& truth = episode->targets[i];
        std::string error;
        const testing::SubtaskScore score = GroundOne(*episode, i, &error);
        const bool right = score.pick_ok && score.place_ok;
        if (!right) failures.push_back(absl::StrCat(family, " ", seed, " ", id, ": ", error));
        EXPECT_TRUE(scene_->MoveObject(truth.object_id, right ? score.moved_pose : truth.pose, truth.z_m).ok());
      }
    }
    return failures;
  }

  absl::StatusOr<SceneResult> DescribeNow() {
    auto obs = scene_->Capture();
    if (!obs.ok()) return obs.status();
    return grounder_->DescribeScene(*obs, scene_->workspace(), absl::InfiniteFuture());
  }

  // Index of the subtask that picks `object_id`.
  static size_t SubtaskOf(const tasks::Episode& episode, const std::string& object_id) {
    for (size_t i = 0; i < episode.targets.size(); ++i) {
      if (episode.targets[i].object_id == object_id) return i;
    }
    return episode.targets.size();
  }

  std::unique_ptr<testing::SimScene> scene_;
  std::unique_ptr<ClassicalGrounder> grounder_;
};

TEST_F(SimScenesTest, EveryFamilyGroundsOnMujocoRenders) {
  for (const std::string family : {"stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters", "assemble-kit"}) {
    for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
      const std::vector<std::string> failures = GroundEpisode(family, 0, split);
      EXPECT_TRUE(failures.empty()) << tasks::SplitName(split) << " " << failures.front();
    }
  }
}

// Family roll-in-bowl-then-lid (issue 16): rolls (2.8 cm octagons, told from 4 cm blocks by height), lids
// (bowl-sized but flat) and a roll inside a bowl of its own colour are found, and every subtask grounds: each
// roll into its bowl, then each lid onto its bowl's rim.
TEST_F(SimScenesTest, RollsAndLidsGroundOnMujocoRenders) {
  for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
    for (int seed : {0, 1, 2}) {
      auto episode = scene_->Reset("roll-in-bowl-then-lid", seed, split);
      ASSERT_TRUE(episode.ok()) << episode.status();
      const int sets = static_cast<int>(episode->subtasks.size()) / 2;
      // In the DAG's order: each answer moves its object where the answer put it, and the set's credit shows
      // whether it went right (roll in: half the set; lid on after it: the whole set).
      for (size_t i = 0; i < episode->subtasks.size(); ++i) {
        std::string error;
        const testing::SubtaskScore score = GroundOne(*episode, i, &error);
        const tasks::PlaceTarget& truth = episode->targets[i];
        const std::string where =
            absl::StrCat(tasks::SplitName(split), " seed ", seed, " ", episode->subtasks[i].text);
        EXPECT_TRUE(score.pick_ok) << where << ": " << error;
        ASSERT_TRUE(scene_->MoveObject(truth.object_id, score.moved_pose, score.moved_z_m).ok());
        auto evaluation = tasks::EvaluateEpisode(*episode, scene_->Poses());
        ASSERT_TRUE(evaluation.ok()) << evaluation.status();
        const int set = static_cast<int>(i) % sets;
        const tasks::ObjectGoalResult& result = evaluation->details[set];
        const double expected = (static_cast<int>(i) < sets ? 0.5 : 1.0) / sets;
        EXPECT_NEAR(result.credit, expected, 1e-9) << where << ": " << result.reason;
        // A lid turns its flats onto the bowl's (both octagons, modulo an eighth turn): at its own yaw it can
        // rest across the bowl's corners (22.5 degrees off) on 3.5 mm of wall, and tipped in when placed a
        // little off centre. Both yaws come from 3 mm pixels: within 6 degrees (4.3 at most seen).
        if (static_cast<int>(i) >= sets) {
          EXPECT_LT(geometry::YawDistance(score.moved_pose.yaw_rad, truth.pose.yaw_rad, M_PI / 4),
                    6.0 * M_PI / 180.0)
              << where << ": lid yaw " << score.moved_pose.yaw_rad << ", bowl yaw " << truth.pose.yaw_rad;
        }
      }
    }
  }
  auto episode = scene_->Reset("roll-in-bowl-then-lid", 4, tasks::Split::kTrain);
  ASSERT_TRUE(episode.ok()) << episode.status();
  const tasks::PlaceTarget& roll = episode->targets[0];
  ASSERT_TRUE(scene_->MoveObject(roll.object_id, roll.pose, roll.z_m).ok());
  auto described = DescribeNow();
  ASSERT_TRUE(described.ok()) << described.status();
  int rolls = 0, lids = 0, bowls = 0;
  bool nested = false;
  const std::string color = episode->subtasks[0].pick.color;
  for (const domain::SceneObject& o : described->scene.objects) {
    rolls += o.label == "roll" ? 1 : 0;
    lids += o.label == "lid" ? 1 : 0;
    bowls += o.category == ObjectCategory::kBowl ? 1 : 0;
    nested = nested || (o.label == "roll" && o.color == color &&
                        std::hypot(o.pose.x_m - roll.pose.x_m, o.pose.y_m - roll.pose.y_m) < 0.02);
  }
  const int sets = static_cast<int>(episode->subtasks.size()) / 2;
  EXPECT_EQ(rolls, sets) << described->scene.text;
  EXPECT_EQ(lids, sets) << described->scene.text;
  EXPECT_EQ(bowls, sets) << described->scene.text;
  EXPECT_TRUE(nested) << "the " << color << " roll in the " << color << " bowl: " << described->scene.text;
}

// Defect: a letter went into the zone's free spot nearest its centre, with a disc-shaped clearance test. The
// first letter took the middle; the next (a K or an E turned diagonally) no longer fitted in the ring left
// and ended 1-3% over the border. These scenes (a rotated zone among them) failed that way.
// Family carry-tray-to-stand (issue 16): the tray (a long plate with a tall handle at each end) and the stand
// (two pedestals side by side) are seen from the render alone, posed within 1 cm and 5 degrees (modulo their
// half turn), the block on the tray stays a block, and each subtask grasps its own handle (left: larger y)
// and puts the tray, moved rigidly the way the answer moves it, with both ends on the pedestals.
TEST_F(SimScenesTest, TrayAndStandAreSeenAndEachHandleGroundsOnMujocoRenders) {
  for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
    for (int seed : {0, 1, 2}) {
      auto episode = scene_->Reset("carry-tray-to-stand", seed, split);
      ASSERT_TRUE(episode.ok()) << episode.status();
      const std::string where = absl::StrCat(tasks::SplitName(split), " seed ", seed);
      const tasks::TaskObject* tray = tasks::FindObject(*episode, "tray");
      const tasks::TaskObject* stand = tasks::FindObject(*episode, "stand");
      ASSERT_NE(tray, nullptr);
      ASSERT_NE(stand, nullptr);
      auto described = DescribeNow();
      ASSERT_TRUE(described.ok()) << described.status();
      int trays = 0, stands = 0, blocks = 0;
      for (const domain::SceneObject& o : described->scene.objects) {
        EXPECT_NE(o.category, ObjectCategory::kUnknown) << where << ": " << described->scene.text;
        const tasks::TaskObject* truth = nullptr;
        if (o.label == "tray") {
          ++trays;
          EXPECT_EQ(o.category, ObjectCategory::kKitPiece);
          EXPECT_EQ(o.color, tray->color) << where;
          EXPECT_NEAR(o.size_x_m, 0.34, 0.02) << where;
          truth = tray;
        } else if (o.label == "stand") {
          ++stands;
          EXPECT_EQ(o.category, ObjectCategory::kZone);
          EXPECT_EQ(o.color, stand->color) << where;
          truth = stand;
        } else if (o.category == ObjectCategory::kBlock) {
          ++blocks;
        }
        if (truth == nullptr) continue;
        EXPECT_LT(std::hypot(o.pose.x_m - truth->pose.x_m, o.pose.y_m - truth->pose.y_m), 0.01)
            << where << " " << o.id;
        EXPECT_LT(geometry::YawDistance(o.pose.yaw_rad, truth->pose.yaw_rad, M_PI), 5.0 * M_PI / 180.0)
            << where << " " << o.id;
      }
      EXPECT_EQ(trays, 1) << where << ": " << described->scene.text;
      EXPECT_EQ(stands, 1) << where << ": " << described->scene.text;
      EXPECT_EQ(blocks, 1) << where << ": the block on the tray; " << described->scene.text;

      for (size_t i = 0; i < episode->subtasks.size(); ++i) {
        std::string error;
        auto obs = scene_->Capture();
        ASSERT_TRUE(obs.ok()) << obs.status();
        GroundSubtaskRequest request;
        request.observation = *obs;
        request.workspace = scene_->workspace();
        request.subtask = episode->subtasks[i];
        request.subtask.pick.object_id.clear();
        request.subtask.target.object_id.clear();
        request.instruction = episode->instruction;
        auto result = grounder_->GroundSubtask(request);
        ASSERT_TRUE(result.ok()) << where << " " << request.subtask.text << ": " << result.status();
        const tasks::PlaceTarget& truth = episode->targets[i];
        const testing::SubtaskScore score =
            testing::ScoreGrounding(*episode, scene_->Poses(), truth, *result);
        // The scorer moves the tray alone (the block riding on it stays behind), so the tray's own target is
        // checked here: the oracle's stand pose, its bottom on the pedestals.
        EXPECT_TRUE(score.pick_ok) << where << " " << request.subtask.text << ": " << score.reason;
        EXPECT_LT(std::hypot(score.moved_pose.x_m - truth.pose.x_m, score.moved_pose.y_m - truth.pose.y_m),
                  0.01)
            << where << " " << request.subtask.text << ": " << score.reason;
        EXPECT_LT(geometry::YawDistance(score.moved_pose.yaw_rad, truth.pose.yaw_rad, M_PI),
                  3.0 * M_PI / 180.0)
            << where << " " << request.subtask.text << ": " << score.reason;
        EXPECT_NEAR(score.moved_z_m, truth.z_m, 0.005) << where << " " << request.subtask.text;
        // The pick on this subtask's own handle: within 1.5 cm of the handle's centre.
        const Eigen::Vector2d grasp = Eigen::Vector2d(tray->pose.x_m, tray->pose.y_m) +
                                      Eigen::Rotation2Dd(tray->pose.yaw_rad) * truth.grasp_point_m;
        EXPECT_LT((result->pick.position_m.head<2>() - grasp).norm(), 0.015)
            << where << " " << request.subtask.text;
        // Its release over the pedestal on the same side: the tray's ends at the stand's, moved rigidly.
        const Eigen::Vector2d seat = Eigen::Vector2d(stand->pose.x_m, stand->pose.y_m) +
                                     Eigen::Rotation2Dd(stand->pose.yaw_rad) * truth.grasp_point_m;
        EXPECT_LT((result->place.position_m.head<2>() - seat).norm(), 0.02)
            << where << " " << request.subtask.text;
      }
      // Unknown handles are refused, naming the field.
      GroundSubtaskRequest unnamed;
      auto obs = scene_->Capture();
      ASSERT_TRUE(obs.ok());
      unnamed.observation = *obs;
      unnamed.workspace = scene_->workspace();
      unnamed.subtask = episode->subtasks[0];
      unnamed.subtask.text = "put the tray on the stand";
      const auto refused = grounder_->GroundSubtask(unnamed);
      EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_THAT(std::string(refused.status().message()), ::testing::HasSubstr("subtask.text"));
      // On the stand (both ends on the pedestals, the block riding in the middle), the tray is still seen
      // there: its handles rise above its plate wherever it lies.
      ASSERT_TRUE(scene_->MoveObject("tray", episode->targets[0].pose, episode->targets[0].z_m).ok());
      for (const tasks::TaskObject& o : episode->objects) {
        if (o.support_id != "tray") continue;
        ASSERT_TRUE(scene_->MoveObject(o.id, episode->targets[0].pose, episode->targets[0].z_m + 0.008).ok());
      }
      auto on_stand = DescribeNow();
      ASSERT_TRUE(on_stand.ok()) << on_stand.status();
      int trays_on_stand = 0;
      for (const domain::SceneObject& o : on_stand->scene.objects) {
        if (o.label != "tray") continue;
        ++trays_on_stand;
        EXPECT_LT(std::hypot(o.pose.x_m - stand->pose.x_m, o.pose.y_m - stand->pose.y_m), 0.01) << where;
      }
      EXPECT_EQ(trays_on_stand, 1) << where << ": " << on_stand->scene.text;
    }
  }
}

// Family fold-cloth (issue 16): the cloth (a MuJoCo composite, its skin a square of its colour 8 mm high) is
// the only object seen, a kit piece labelled "cloth" of its colour, centred within 1 cm and 0.23 m wide
// within 1.5 cm; each subtask picks within 12 mm (xy) of its near corner's node (the simulator's corner
// state; under half the 27.5 mm node spacing, so the node nearest the cup, which suction welds, is that
// corner) and releases within 12 mm of its far corner's, one cloth height above the pick, the place object
// the cloth itself. A fold naming no side, or without "onto", is refused naming subtask.text.
TEST_F(SimScenesTest, TheClothIsSeenAndEachCornerFoldGroundsOnMujocoRenders) {
  constexpr double kCornerBoundM = 0.012;
  for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
    for (int seed : {0, 1, 2}) {
      auto episode = scene_->Reset("fold-cloth", seed, split);
      ASSERT_TRUE(episode.ok()) << episode.status();
      const std::string where = absl::StrCat(tasks::SplitName(split), " seed ", seed);
      ASSERT_EQ(episode->objects.size(), 1u);
      const tasks::TaskObject& cloth = episode->objects[0];
      auto described = DescribeNow();
      ASSERT_TRUE(described.ok()) << described.status();
      ASSERT_EQ(described->scene.objects.size(), 1u) << where << ": " << described->scene.text;
      const domain::SceneObject& seen = described->scene.objects[0];
      EXPECT_EQ(seen.category, ObjectCategory::kKitPiece) << where;
      EXPECT_EQ(seen.label, "cloth") << where;
      EXPECT_EQ(seen.color, cloth.color) << where;
      EXPECT_LT(std::hypot(seen.pose.x_m - cloth.pose.x_m, seen.pose.y_m - cloth.pose.y_m), 0.01) << where;
      EXPECT_NEAR(seen.size_x_m, 0.23, 0.015) << where;
      EXPECT_NEAR(seen.size_y_m, 0.23, 0.015) << where;

      const tasks::ObjectPoseMap poses = scene_->Poses();
      auto corner_xy = [&](int corner) -> Eigen::Vector2d {
        auto it = poses.find(tasks::ClothCornerId(cloth.id, corner));
        EXPECT_NE(it, poses.end()) << where << ": no state of corner " << corner;
        return it == poses.end() ? Eigen::Vector2d(1e9, 1e9)
                                 : Eigen::Vector2d(it->second.position_m.head<2>());
      };
      auto obs = scene_->Capture();
      ASSERT_TRUE(obs.ok()) << obs.status();
      GroundSubtaskRequest request;
      request.observation = *obs;
      request.workspace = scene_->workspace();
      request.instruction = episode->instruction;
      for (size_t i = 0; i < episode->subtasks.size(); ++i) {
        const tasks::PlaceTarget& truth = episode->targets[i];
        request.subtask = episode->subtasks[i];
        request.subtask.pick.object_id.clear();
        request.subtask.target.object_id.clear();
        auto result = grounder_->GroundSubtask(request);
        ASSERT_TRUE(result.ok()) << where << " " << request.subtask.text << ": " << result.status();
        EXPECT_LT((result->pick.position_m.head<2>() - corner_xy(truth.fold_corner)).norm(), kCornerBoundM)
            << where << " " << request.subtask.text;
        EXPECT_LT((result->place.position_m.head<2>() - corner_xy(truth.fold_onto_corner)).norm(),
                  kCornerBoundM)
            << where << " " << request.subtask.text;
        EXPECT_NEAR(result->pick.position_m.z(), cloth.height_m, 0.003) << where;
        EXPECT_NEAR(result->place.position_m.z() - result->pick.position_m.z(), cloth.height_m, 0.003)
            << where;
        EXPECT_EQ(result->pick_object_id, seen.id) << where;
        EXPECT_EQ(result->place_object_id, seen.id) << where;
      }
      request.subtask = episode->subtasks[0];
      for (const auto& [text, named] : std::vector<std::pair<std::string, std::string>>{
               {"fold the near middle corner of the cloth onto its far left corner", "near middle"},
               {"fold the near left corner of the cloth", "onto"},
               {"fold the near left corner of the cloth onto its middle", "its middle"}}) {
        request.subtask.text = text;
        const auto refused = grounder_->GroundSubtask(request);
        EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument) << text;
        EXPECT_THAT(std::string(refused.status().message()), ::testing::HasSubstr("subtask.text")) << text;
        EXPECT_THAT(std::string(refused.status().message()), ::testing::HasSubstr(named)) << text;
      }
    }
  }
}

TEST_F(SimScenesTest, LettersFitWhollyInsideTheZone) {
  for (int seed : {28, 38, 45}) {
    const std::vector<std::string> failures = GroundEpisode("symmetric-letters", seed, tasks::Split::kTrain);
    EXPECT_TRUE(failures.empty()) << failures.front();
  }
}

// Defect: a piece that missed its hole by a few millimetres hid most of the marking, so the retried subtask
// got NOT_FOUND "no place target matches category=kit_hole label=U" (full-system bench, eval seed 1032).
TEST_F(SimScenesTest, HoleHalfCoveredByAMisplacedPieceIsFound) {
  auto episode = scene_->Reset("assemble-kit", 1032, tasks::Split::kEval);
  ASSERT_TRUE(episode.ok()) << episode.status();
  size_t u = episode->targets.size();
  for (size_t i = 0; i < episode->subtasks.size(); ++i) {
    if (episode->subtasks[i].pick.label == "U") u = i;
  }
  ASSERT_LT(u, episode->targets.size());
  const tasks::PlaceTarget& truth = episode->targets[u];
  // Off by 7 mm and 20 degrees: outside the 1 cm / 15 degree tolerance, so the orchestrator retries.
  const domain::Se2Pose missed{truth.pose.x_m + 0.006, truth.pose.y_m - 0.004, truth.pose.yaw_rad + 0.35};
  ASSERT_TRUE(scene_->MoveObject(truth.object_id, missed, truth.z_m).ok());
  auto described = DescribeNow();
  ASSERT_TRUE(described.ok()) << described.status();
  bool u_hole = false;
  for (const domain::SceneObject& o : described->scene.objects) {
    u_hole = u_hole || (o.category == ObjectCategory::kKitHole && o.label == "U");
  }
  EXPECT_TRUE(u_hole) << described->scene.text;
  std::string error;
  const testing::SubtaskScore score = GroundOne(*episode, u, &error);
  EXPECT_TRUE(score.pick_ok && score.place_ok) << error;
}

// Defect: a piece seated in its hole hid the hole entirely, and "the middle stairs hole" was then chosen
// among the holes still visible (and as the one nearest their mean, not the median the family names).
TEST_F(SimScenesTest, SeatedPiecesKeepTheirHolesForLocationWords) {
  auto episode = scene_->Reset("assemble-kit", 1015, tasks::Split::kEval);
  ASSERT_TRUE(episode.ok()) << episode.status();
  size_t middle = episode->targets.size();
  for (size_t i = 0; i < episode->subtasks.size(); ++i) {
    if (episode->subtasks[i].target.description.find("middle") != std::string::npos) middle = i;
  }
  ASSERT_LT(middle, episode->targets.size());
  for (size_t i = 0; i < episode->targets.size(); ++i) {
    if (i == middle) continue;
    ASSERT_TRUE(scene_->MoveObject(episode->targets[i].object_id, episode->targets[i].pose,
                                   episode->targets[i].z_m).ok());
  }
  auto described = DescribeNow();
  ASSERT_TRUE(described.ok()) << described.status();
  int holes = 0;
  for (const domain::SceneObject& o : described->scene.objects) holes += o.category == ObjectCategory::kKitHole;
  EXPECT_EQ(holes, 5) << described->scene.text;
  std::string error;
  const testing::SubtaskScore score = GroundOne(*episode, middle, &error);
  EXPECT_TRUE(score.pick_ok && score.place_ok) << error;
}

// Issue 20 (outcomes true on hardware): the orchestrator credits a kit piece only when the camera sees it
// turned like its hole, modulo the shape's symmetry (SceneObject.yaw_symmetry_rad), within 15 deg. On MuJoCo
// renders each hole is seen with its shape's symmetry before the pieces go in; each piece seated at its goal
// is seen with a symmetry too and within 15 deg of its hole, and one turned 40 deg past its goal is seen more
// than 15 deg off. Objects that are not kit holes or pieces say 0 (unknown).
TEST_F(SimScenesTest, SeatedKitPiecesAreSeenTurnedLikeTheirHolesAndATurnedOneIsNot) {
  constexpr double kTolerance = 15.0 * M_PI / 180.0;
  for (const auto& [seed, split] : std::vector<std::pair<int, tasks::Split>>{{1000, tasks::Split::kEval},
                                                                             {1001, tasks::Split::kEval},
                                                                             {1002, tasks::Split::kEval},
                                                                             {0, tasks::Split::kTrain},
                                                                             {1, tasks::Split::kTrain}}) {
    auto episode = scene_->Reset("assemble-kit", seed, split);
    ASSERT_TRUE(episode.ok()) << episode.status();
    auto before = DescribeNow();
    ASSERT_TRUE(before.ok()) << before.status();
    std::vector<domain::SceneObject> holes;
    for (const domain::SceneObject& o : before->scene.objects) {
      if (o.category == ObjectCategory::kKitHole) {
        EXPECT_GT(o.yaw_symmetry_rad, 0.0) << seed << " " << o.id << " " << o.label;
        holes.push_back(o);
      } else if (o.category != ObjectCategory::kKitPiece) {
        EXPECT_EQ(o.yaw_symmetry_rad, 0.0) << seed << " " << o.id;
      }
    }
    ASSERT_FALSE(holes.empty()) << seed;
    // The last piece goes in turned 40 deg past its goal; the others at their goals.
    const size_t turned = episode->targets.size() - 1;
    for (size_t i = 0; i < episode->targets.size(); ++i) {
      domain::Se2Pose pose = episode->targets[i].pose;
      if (i == turned) pose.yaw_rad += 40.0 * M_PI / 180.0;
      ASSERT_TRUE(scene_->MoveObject(episode->targets[i].object_id, pose, episode->targets[i].z_m).ok());
    }
    auto after = DescribeNow();
    ASSERT_TRUE(after.ok()) << after.status();
    for (size_t i = 0; i < episode->targets.size(); ++i) {
      const domain::Se2Pose& goal = episode->targets[i].pose;
      const domain::SceneObject* piece = nullptr;
      for (const domain::SceneObject& o : after->scene.objects) {
        if (o.category == ObjectCategory::kKitPiece &&
            std::hypot(o.pose.x_m - goal.x_m, o.pose.y_m - goal.y_m) < 0.03)
          piece = &o;
      }
      ASSERT_NE(piece, nullptr) << seed << " piece of " << episode->targets[i].object_id
                                << " not seen at its goal: " << after->scene.text;
      const domain::SceneObject* hole = nullptr;
      for (const domain::SceneObject& h : holes) {
        if (hole == nullptr || std::hypot(h.pose.x_m - goal.x_m, h.pose.y_m - goal.y_m) <
                                   std::hypot(hole->pose.x_m - goal.x_m, hole->pose.y_m - goal.y_m))
          hole = &h;
      }
      ASSERT_GT(piece->yaw_symmetry_rad, 0.0) << seed << " " << piece->id << " shape not matched";
      const double turn =
          geometry::YawDistance(piece->pose.yaw_rad, hole->pose.yaw_rad, hole->yaw_symmetry_rad);
      std::printf("seed %d %s in %s (%s): turned %.1f deg%s\n", seed, piece->label.c_str(), hole->id.c_str(),
                  hole->label.c_str(), turn * 180.0 / M_PI, i == turned ? " (turned 40 deg)" : "");
      if (i == turned && hole->yaw_symmetry_rad > 2 * 40.0 * M_PI / 180.0) {
        EXPECT_GT(turn, kTolerance) << seed << " " << piece->label;
      } else if (i != turned) {
        EXPECT_LE(turn, kTolerance) << seed << " " << piece->label;
      }
    }
  }
}

// Defect class: spurious zones (a bowl's floor around the block inside it, shaded faces of blocks, the kit)
// and unrecognised objects. With every object at its goal, the scene holds exactly the episode's zones.
// Issue 20 point 4c: on symmetric-letters train seeds 335 and 1168 (found by exs2d_grounding_sim_bench over
// seeds 0-399 and 1000-1199) the brown zone was never detected. Every palette colour either split uses must be
// found as a zone: for each split and each of its colours, the first seeds whose zone has that colour, in the
// two zone families.
TEST_F(SimScenesTest, AZoneOfEveryPaletteColourIsFoundOnBothSplits) {
  struct Case {
    std::string family;
    int seed;
    tasks::Split split;
  };
  std::vector<Case> cases = {{"symmetric-letters", 335, tasks::Split::kTrain},
                             {"symmetric-letters", 1168, tasks::Split::kTrain}};
  for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
    for (const std::string family : {"symmetric-letters", "stack-blocks-in-zone"}) {
      std::set<std::string> seen;
      for (int seed = 0; seed < 60 && seen.size() < 7; ++seed) {
        auto family_ptr = tasks::CreateTaskFamily(family);
        ASSERT_TRUE(family_ptr.ok());
        tasks::GenerateOptions options;
        options.seed = seed;
        options.split = split;
        auto episode = (*family_ptr)->Generate(options);
        ASSERT_TRUE(episode.ok()) << episode.status();
        for (const tasks::TaskObject& o : episode->objects) {
          if (o.category == ObjectCategory::kZone && seen.insert(o.color).second) cases.push_back({family, seed, split});
        }
      }
      EXPECT_EQ(seen.size(), 7u) << family << " " << tasks::SplitName(split) << ": every split colour as a zone";
    }
  }
  std::set<std::string> colours;
  for (const Case& c : cases) {
    auto episode = scene_->Reset(c.family, c.seed, c.split);
    ASSERT_TRUE(episode.ok()) << episode.status();
    std::string zone_color;
    for (const tasks::TaskObject& o : episode->objects) {
      if (o.category == ObjectCategory::kZone) zone_color = o.color;
    }
    auto described = DescribeNow();
    ASSERT_TRUE(described.ok()) << described.status();
    int found = 0;
    for (const domain::SceneObject& o : described->scene.objects) {
      found += o.category == ObjectCategory::kZone && o.color == zone_color;
    }
    EXPECT_EQ(found, 1) << c.family << " " << tasks::SplitName(c.split) << " seed " << c.seed << ": the " << zone_color
                        << " zone; seen: " << described->scene.text;
    colours.insert(zone_color);
  }
  EXPECT_EQ(colours.size(), 11u) << "every palette colour";
}

TEST_F(SimScenesTest, NoSpuriousZonesWhenObjectsAreAtTheirGoals) {
  for (const std::string family : {"blocks-in-bowls", "stack-blocks-in-zone", "assemble-kit"}) {
    for (int seed : {1, 2, 3}) {
      auto episode = scene_->Reset(family, seed, tasks::Split::kEval);
      ASSERT_TRUE(episode.ok()) << episode.status();
      int zones = 0;
      for (const tasks::TaskObject& o : episode->objects) zones += o.category == ObjectCategory::kZone;
      auto levels = domain::ComputeLevels(episode->subtasks);
      ASSERT_TRUE(levels.ok());
      for (const auto& level : *levels) {
        for (const std::string& id : level) {
          size_t i = 0;
          while (episode->subtasks[i].id != id) ++i;
          const tasks::PlaceTarget& t = episode->targets[i];
          ASSERT_TRUE(scene_->MoveObject(t.object_id, t.pose, t.z_m).ok());
        }
      }
      auto described = DescribeNow();
      ASSERT_TRUE(described.ok()) << described.status();
      int seen_zones = 0;
      for (const domain::SceneObject& o : described->scene.objects) {
        seen_zones += o.category == ObjectCategory::kZone;
        EXPECT_NE(o.category, ObjectCategory::kUnknown) << family << " " << seed << ": " << o.id;
      }
      EXPECT_EQ(seen_zones, zones) << family << " " << seed << ": " << described->scene.text;
    }
  }
}

// The true footprint of an object as it lies now: its colliding boxes sampled every millimetre, world xy.
std::vector<Eigen::Vector2d> TrueFootprint(const tasks::TaskObject& object, const tasks::ObjectPose3& pose) {
  std::vector<Eigen::Vector2d> points;
  const double yaw = tasks::YawOf(pose.orientation);
  for (const tasks::GeometryBox& box : object.boxes) {
    if (!box.collides) continue;
    for (double x = -box.half_extents_m.x(); x <= box.half_extents_m.x(); x += 0.001) {
      for (double y = -box.half_extents_m.y(); y <= box.half_extents_m.y(); y += 0.001) {
        const Eigen::Vector2d in_object =
            box.center_m.head<2>() + Eigen::Rotation2Dd(box.yaw_rad) * Eigen::Vector2d(x, y);
        points.push_back(pose.position_m.head<2>() + Eigen::Rotation2Dd(yaw) * in_object);
      }
    }
  }
  return points;
}

// Every other object's colliding boxes as they lie now, as obstacles for the fingers.
std::vector<GraspObstacle> TrueObstacles(const tasks::Episode& episode, const tasks::ObjectPoseMap& poses,
                                         const std::string& skip) {
  std::vector<GraspObstacle> out;
  for (const tasks::TaskObject& object : episode.objects) {
    if (object.id == skip || poses.count(object.id) == 0) continue;
    const tasks::ObjectPose3& pose = poses.at(object.id);
    const double yaw = tasks::YawOf(pose.orientation);
    for (const tasks::GeometryBox& box : object.boxes) {
      if (!box.collides) continue;
      GraspObstacle o;
      o.center_m = pose.position_m.head<2>() + Eigen::Rotation2Dd(yaw) * box.center_m.head<2>();
      o.yaw_rad = yaw + box.yaw_rad;
      o.size_m = 2.0 * box.half_extents_m.head<2>();
      o.top_m = pose.position_m.z() + box.center_m.z() + box.half_extents_m.z();
      out.push_back(o);
    }
  }
  return out;
}

// Issue 15: a request naming the gripper cell's end effector (deploy/cells/sim_gripper.yaml, as the arm
// gateway reports it) gets gripper grasps from the default grounder, no setting of its own: each letter and
// kit piece is grasped across a line of its true shape whose contacts fit the 7 cm stroke, with the tool
// within 2 mm of their midpoint (closing does not push the piece sideways by more), and both open fingers
// clear of every other object's true boxes at the pick.
TEST_F(SimScenesTest, GripperGraspsOfLettersAndPiecesFitTheirTrueShapeOnMujocoRenders) {
  absl::StatusOr<cell::CellConfig> cell = cell::LoadCellConfigFile("deploy/cells/sim_gripper.yaml");
  ASSERT_TRUE(cell.ok()) << cell.status();
  const cell::ParallelGripperConfig& fingers = cell->arms[0].end_effector.gripper;
  ASSERT_TRUE(cell->arms[0].end_effector.is_parallel_gripper());
  EndEffector end_effector;
  end_effector.kind = EndEffectorKind::kParallelGripper;
  end_effector.stroke_m = fingers.stroke_m;
  end_effector.finger_width_m = fingers.finger_width_m;
  end_effector.finger_thickness_m = fingers.finger_thickness_m;
  end_effector.grasp_depth_m = fingers.grasp_depth_m;
  GripperGeometry gripper;
  gripper.stroke_m = fingers.stroke_m;
  gripper.finger_width_m = fingers.finger_width_m;
  gripper.finger_thickness_m = fingers.finger_thickness_m;
  gripper.grasp_depth_m = fingers.grasp_depth_m;
  auto planner = GripperGraspPlanner::Create(gripper);
  ASSERT_TRUE(planner.ok());
  int checked = 0;
  for (const std::string family : {"symmetric-letters", "assemble-kit"}) {
    for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
      for (int seed : {0, 1}) {
        auto episode = scene_->Reset(family, seed, split);
        ASSERT_TRUE(episode.ok()) << episode.status();
        auto obs = scene_->Capture();
        ASSERT_TRUE(obs.ok()) << obs.status();
        const tasks::ObjectPoseMap poses = scene_->Poses();
        for (size_t i = 0; i < episode->subtasks.size(); ++i) {
          const std::string where =
              absl::StrCat(family, " ", tasks::SplitName(split), " ", seed, " ", episode->subtasks[i].id);
          GroundSubtaskRequest request;
          request.observation = *obs;
          request.workspace = scene_->workspace();
          request.subtask = episode->subtasks[i];
          request.subtask.pick.object_id.clear();
          request.subtask.target.object_id.clear();
          request.end_effector = end_effector;
          auto result = grounder_->GroundSubtask(request);
          ASSERT_TRUE(result.ok()) << where << ": " << result.status();
          const std::string& id = episode->targets[i].object_id;
          const tasks::TaskObject* object = tasks::FindObject(*episode, id);
          ASSERT_NE(object, nullptr) << where;
          const std::vector<Eigen::Vector2d> shape = TrueFootprint(*object, poses.at(id));
          const Eigen::Vector2d center = result->pick.position_m.head<2>();
          const Eigen::Vector2d u(std::cos(result->pick.yaw_rad), std::sin(result->pick.yaw_rad));
          const Eigen::Vector2d v(-u.y(), u.x());
          double lo = 1e9, hi = -1e9;
          for (const Eigen::Vector2d& p : shape) {
            if (std::abs((p - center).dot(v)) > 0.5 * gripper.finger_width_m) continue;
            lo = std::min(lo, (p - center).dot(u));
            hi = std::max(hi, (p - center).dot(u));
          }
          ASSERT_LT(lo, hi) << where << ": the closing line misses the piece";
          EXPECT_LT(hi - lo, gripper.stroke_m) << where;
          EXPECT_LT(std::abs(0.5 * (lo + hi)), 0.002)
              << where << " " << object->label << ": contacts at " << lo << ", " << hi << " yaw "
              << result->pick.yaw_rad << " width " << result->object_size_x_m << " tool "
              << center.transpose() << " object at " << poses.at(id).position_m.transpose() << " yaw "
              << tasks::YawOf(poses.at(id).orientation);
          EXPECT_NEAR(result->object_size_x_m, hi - lo, 0.00625) << where;
          const double tip_m = object->height_m - std::min(gripper.grasp_depth_m, 0.5 * object->height_m);
          EXPECT_GT(planner->FingerClearance(center, result->pick.yaw_rad, tip_m,
                                             TrueObstacles(*episode, poses, id)),
                    0.0)
              << where;
          ++checked;
        }
      }
    }
  }
  EXPECT_GE(checked, 8);
}

// The least and the largest of some errors, printed in millimetres.
struct Range {
  double low = std::numeric_limits<double>::infinity(), high = -std::numeric_limits<double>::infinity();
  void Add(double value) { low = std::min(low, value), high = std::max(high, value); }
  std::string Text() const { return absl::StrFormat("%+.1f to %+.1f", low * 1e3, high * 1e3); }
};

// How far the measured bowl may be from the sim's (meters, measured minus true): the walls never thinner and
// at most 3 mm thicker; the inside (what the fingers have) never more than half a millimetre wider.
constexpr double kSizeLow = -0.0035, kSizeHigh = 0.0035;
constexpr double kWallLow = 0.0, kWallHigh = 0.003;
constexpr double kInsideLow = -0.007, kInsideHigh = 0.0005;

// Issue 15: each bowl's opening, measured from a MuJoCo render, against the sim's bowl (sim/tasks
// object_factory: an octagon 12 cm across its flats, 6 mm walls, a 3 mm floor). The heightmap keeps each
// bin's highest point, so a side's extreme pixel lies anywhere within a pixel of it; the measurement matches
// areas instead (container_opening.h). Before, the walls read 12-13 mm (the extreme pixels outside and in),
// the inside up to 13.1 mm narrower, the footprint 0 to +7.8 mm. Now (printed by the test; 37 bowls, seeds
// 0-2, both splits): walls +1.4 to +2.4 mm thicker than the true 6 mm, the inside (between the walls' inner
// faces) 0.1 to 5.7 mm narrower, the footprint -2.8 to +3.1 mm; bounds below. Also the floor within 2 mm,
// the corners' chamfer within 2 px, the centre within a pixel and the flats' yaw within 5 degrees (mod 45).
TEST_F(SimScenesTest, BowlOpeningsMatchTheSimsBowlGeometryOnMujocoRenders) {
  const double pixel = grounder_->pixel_size_m();
  const double across = tasks::kBowlAcrossFlatsM, wall = tasks::kBowlWallThicknessM;
  const double inner = across - 2 * wall;
  const double corner_cut =
      0.5 * (across - across * std::tan(M_PI / 8.0));  // Octagon side: across x tan 22.5°.
  int bowls = 0;
  Range size_error, wall_error, inside_error;
  double worst_yaw = 0, worst_centre = 0;
  for (tasks::Split split : {tasks::Split::kTrain, tasks::Split::kEval}) {
    for (int seed : {0, 1, 2}) {
      auto episode = scene_->Reset("blocks-in-bowls", seed, split);
      ASSERT_TRUE(episode.ok()) << episode.status();
      auto described = DescribeNow();
      ASSERT_TRUE(described.ok()) << described.status();
      const tasks::ObjectPoseMap poses = scene_->Poses();
      for (const tasks::TaskObject& truth : episode->objects) {
        if (truth.category != ObjectCategory::kBowl) continue;
        const std::string where = absl::StrCat(tasks::SplitName(split), " ", seed, " ", truth.id);
        const Eigen::Vector2d at = poses.at(truth.id).position_m.head<2>();
        const domain::SceneObject* seen = nullptr;
        for (const domain::SceneObject& o : described->scene.objects) {
          if (o.category == ObjectCategory::kBowl &&
              (Eigen::Vector2d(o.pose.x_m, o.pose.y_m) - at).norm() < 0.02) {
            seen = &o;
          }
        }
        ASSERT_NE(seen, nullptr) << where << ": not described";
        ASSERT_TRUE(seen->opening.has_value()) << where << ": no opening";
        const domain::ContainerOpening& opening = *seen->opening;
        const double centre = (Eigen::Vector2d(seen->pose.x_m, seen->pose.y_m) - at).norm();
        EXPECT_LT(centre, pixel) << where;
        worst_centre = std::max(worst_centre, centre);
        for (double size : {seen->size_x_m, seen->size_y_m}) {
          EXPECT_GE(size - across, kSizeLow) << where;
          EXPECT_LE(size - across, kSizeHigh) << where;
          const double inside = size - 2 * opening.wall_thickness_m;
          EXPECT_GE(inside - inner, kInsideLow) << where;
          EXPECT_LE(inside - inner, kInsideHigh) << where;
          size_error.Add(size - across);
          inside_error.Add(inside - inner);
        }
        EXPECT_GE(opening.wall_thickness_m - wall, kWallLow) << where;
        EXPECT_LE(opening.wall_thickness_m - wall, kWallHigh) << where;
        wall_error.Add(opening.wall_thickness_m - wall);
        EXPECT_NEAR(opening.floor_height_m, tasks::kBowlFloorThicknessM, 0.002) << where;
        EXPECT_NEAR(opening.corner_cut_m, corner_cut, 2 * pixel) << where;
        const double turn =
            std::remainder(seen->pose.yaw_rad - tasks::YawOf(poses.at(truth.id).orientation), M_PI / 4);
        EXPECT_LT(std::abs(turn), 5.0 * M_PI / 180) << where;
        worst_yaw = std::max(worst_yaw, std::abs(turn));
        ++bowls;
      }
    }
  }
  EXPECT_GE(bowls, 6);
  std::cout << "bowls " << bowls << ": footprint " << size_error.Text() << ", walls " << wall_error.Text()
            << ", inside " << inside_error.Text() << " (mm from the truth), centre up to "
            << worst_centre * 1e3 << " mm, yaw up to " << worst_yaw * 180 / M_PI << " deg\n";
}

}  // namespace
}  // namespace exs2d::grounding
