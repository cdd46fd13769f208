// The committed weights (weights/exs2d_learned.pt) load and ground committed evaluation observations
// (testdata/eval-sample: one eval-split episode per family, recorded with exs2d_record_demos, never trained
// on) within tolerance of the scripted demonstrator's pick and place, as the grounding service would; and
// they still choose exactly what they chose before the serving speed work
// (testdata/eval-sample-decisions.json).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_dataset.h"
#include "common/geometry/angles.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/object_query.h"

namespace exs2d::grounding::learned {
namespace {

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr ? std::string(root) + "/" : std::string()) + relative;
}

constexpr char kDir[] = "services/grounding/backends/learned/";
constexpr double kPickToleranceM = 0.02;
constexpr double kPlaceToleranceM = 0.02;
constexpr double kTurnToleranceRad = 15.0 * M_PI / 180.0;
// Floors a little under what the committed weights reach on these 19 steps (19 picks and 18 places within
// 2 cm, and 4 of the 5 kit turns within 15° modulo the piece's symmetry, when committed on 2026-12-24;
// README.md): a broken load, a changed input convention, a decoding bug or lost rotation guidance drops
// below them.
constexpr int kMinPicks = 17;
constexpr int kMinPlaces = 16;
constexpr int kMinKitTurns = 3;

// Rotational symmetry of the sample's kit shapes (sim/tasks/kit_shape_table.cc: X a quarter turn; triangle
// none), by the piece's label.
double KitSymmetryRad(const std::string& label) { return label == "X" ? M_PI / 2.0 : 2.0 * M_PI; }

GroundSubtaskRequest RequestFor(const demos::DemoEpisode& episode, const demos::DemoStep& step) {
  const demos::WorkspaceBounds& w = episode.header.workspace;
  GroundSubtaskRequest request;
  request.observation = *ObservationFromDecoded(step.observation, "observation");
  request.workspace = w;
  request.subtask = step.subtask;
  request.subtask.pick.object_id.clear();
  request.subtask.target.object_id.clear();
  request.instruction = episode.header.instruction;
  return request;
}

// The speed work on the backend (threads, inference mode, batched crops, kernels) must not change what it
// chooses: every step of the eval sample, in every mask mode, gives the pick and place (to the micrometre,
// i.e. the same pixel), the turn bin, the refinement and the picked object recorded before that work
// (testdata/eval-sample-decisions.json, written by exs2d_grounding_learned_profile --decisions_out), or is
// refused with the same code.
TEST(CommittedWeightsTest, ChoicesMatchTheRecordedDecisions) {
  LearnedConfig config;
  config.model_path = SourcePath(std::string(kDir) + "weights/exs2d_learned.pt");
  absl::StatusOr<std::unique_ptr<LearnedGrounder>> grounder = LearnedGrounder::Create(config);
  ASSERT_TRUE(grounder.ok()) << grounder.status();
  absl::StatusOr<demos::DemoDataset> dataset =
      demos::DemoDataset::Open(SourcePath(std::string(kDir) + "testdata/eval-sample"));
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  std::ifstream in(SourcePath(std::string(kDir) + "testdata/eval-sample-decisions.json"));
  ASSERT_TRUE(in.good());
  const nlohmann::json recorded = nlohmann::json::parse(in);
  const int rotations = (*grounder)->model().network->shape().rotations;
  constexpr double kSamePointM = 1e-6;  // A pixel is 3.125 mm.
  int compared = 0;
  for (const char* mode_name : {"adaptive", "fixed", "none"}) {
    const nlohmann::json& expected = recorded.at("modes").at(mode_name);
    size_t next = 0;
    for (size_t e = 0; e < dataset->episodes().size(); ++e) {
      absl::StatusOr<demos::DemoEpisode> episode = dataset->ReadEpisode(e);
      ASSERT_TRUE(episode.ok()) << episode.status();
      for (const demos::DemoStep& step : episode->steps) {
        ASSERT_LT(next, expected.size());
        const nlohmann::json& want = expected[next++];
        ASSERT_EQ(want.at("episode").get<std::string>(), episode->header.id);
        ASSERT_EQ(want.at("step").get<int>(), step.index);
        const std::string where = absl::StrCat(mode_name, " ", episode->header.id, " step ", step.index);
        GroundSubtaskRequest request = RequestFor(*episode, step);
        request.mask_mode = *ParseMaskMode(mode_name);
        const absl::StatusOr<GroundingResult> result = (*grounder)->GroundSubtask(request);
        ++compared;
        if (want.contains("error")) {
          EXPECT_FALSE(result.ok()) << where;
          EXPECT_EQ(absl::StatusCodeToString(result.status().code()), want.at("error").get<std::string>())
              << where;
          continue;
        }
        ASSERT_TRUE(result.ok()) << where << ": " << result.status();
        EXPECT_NEAR(result->pick.position_m.x(), want.at("pick_xy_m")[0].get<double>(), kSamePointM) << where;
        EXPECT_NEAR(result->pick.position_m.y(), want.at("pick_xy_m")[1].get<double>(), kSamePointM) << where;
        EXPECT_NEAR(result->place.position_m.x(), want.at("place_xy_m")[0].get<double>(), kSamePointM)
            << where;
        EXPECT_NEAR(result->place.position_m.y(), want.at("place_xy_m")[1].get<double>(), kSamePointM)
            << where;
        const long turn =
            std::lround(geometry::WrapAngle(result->place.yaw_rad - result->pick.yaw_rad, 2.0 * M_PI) /
                        (2.0 * M_PI / rotations));
        EXPECT_EQ((turn % rotations + rotations) % rotations, want.at("turn_bin").get<long>()) << where;
        EXPECT_EQ(result->refined, want.at("refined").get<bool>()) << where;
        EXPECT_EQ(result->pick_object_id, want.at("pick_object_id").get<std::string>()) << where;
      }
    }
    EXPECT_EQ(next, expected.size()) << mode_name;
  }
  EXPECT_EQ(compared, 3 * 19);
}

TEST(CommittedWeightsTest, GroundEvaluationObservationsWithinTolerance) {
  LearnedConfig config;
  config.model_path = SourcePath(std::string(kDir) + "weights/exs2d_learned.pt");
  absl::StatusOr<std::unique_ptr<LearnedGrounder>> grounder = LearnedGrounder::Create(config);
  ASSERT_TRUE(grounder.ok()) << grounder.status();
  absl::StatusOr<demos::DemoDataset> dataset = demos::DemoDataset::Open(SourcePath(std::string(kDir) + "testdata/eval-sample"));
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  ASSERT_EQ(dataset->info().split, "eval");
  // The turn is scored where the family's reward scores it (assemble-kit: kit pieces within 15°); elsewhere
  // the object's symmetry or the target makes any turn right.
  int steps = 0, picks = 0, places = 0, turns = 0, turn_steps = 0;
  std::map<std::string, int> family_ok;
  for (size_t e = 0; e < dataset->episodes().size(); ++e) {
    absl::StatusOr<demos::DemoEpisode> episode = dataset->ReadEpisode(e);
    ASSERT_TRUE(episode.ok()) << episode.status();
    for (const demos::DemoStep& step : episode->steps) {
      const GroundSubtaskRequest request = RequestFor(*episode, step);
      absl::StatusOr<GroundingResult> result = (*grounder)->GroundSubtask(request);
      ++steps;
      if (!result.ok()) {
        ADD_FAILURE() << episode->header.id << " step " << step.index << ": " << result.status();
        continue;
      }
      const double pick_error = (result->pick.position_m.head<2>() - step.pick.position_m.head<2>()).norm();
      const double place_error = (result->place.position_m.head<2>() - step.place.position_m.head<2>()).norm();
      const double turn = result->place.yaw_rad - result->pick.yaw_rad;
      const double demonstrated = step.place.yaw_rad - step.pick.yaw_rad;
      const double period =
          episode->header.family == "assemble-kit" ? KitSymmetryRad(step.subtask.pick.label) : 2.0 * M_PI;
      const double turn_error = std::abs(std::remainder(turn - demonstrated, period));
      picks += pick_error <= kPickToleranceM;
      places += place_error <= kPlaceToleranceM;
      if (episode->header.family == "assemble-kit") {
        ++turn_steps;
        turns += turn_error <= kTurnToleranceRad;
      }
      family_ok[episode->header.family] += pick_error <= kPickToleranceM && place_error <= kPlaceToleranceM;
      std::printf("%-28s step %d: pick %.1f mm, place %.1f mm, turn %.1f deg\n", episode->header.id.c_str(),
                  step.index, 1000 * pick_error, 1000 * place_error, turn_error * 180.0 / M_PI);
    }
  }
  ASSERT_EQ(steps, 19);
  std::printf("within tolerance: pick %d/%d, place %d/%d, kit turn %d/%d\n", picks, steps, places, steps, turns,
              turn_steps);
  EXPECT_GE(picks, kMinPicks);
  EXPECT_GE(places, kMinPlaces);
  EXPECT_EQ(turn_steps, 5);
  EXPECT_GE(turns, kMinKitTurns);
}

}  // namespace
}  // namespace exs2d::grounding::learned
