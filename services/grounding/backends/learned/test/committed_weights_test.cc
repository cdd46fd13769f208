// The committed weights (weights/exs2d_learned.pt) load and ground committed evaluation observations
// (testdata/eval-sample: one eval-split episode per family, recorded with exs2d_record_demos, never trained
// on) within tolerance of the scripted demonstrator's pick and place, as the grounding service would.
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "common/demos/demo_dataset.h"
#include "services/grounding/backends/learned/learned_grounder.h"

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
    const demos::WorkspaceBounds& w = episode->header.workspace;
    for (const demos::DemoStep& step : episode->steps) {
      GroundSubtaskRequest request;
      request.observation = *ObservationFromDecoded(step.observation, "observation");
      request.workspace = {w.x_min_m, w.x_max_m, w.y_min_m, w.y_max_m, w.z_min_m, w.z_max_m};
      request.subtask = step.subtask;
      request.subtask.pick.object_id.clear();
      request.subtask.target.object_id.clear();
      request.instruction = episode->header.instruction;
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
