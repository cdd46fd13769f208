#include "services/grounding/backends/learned/training/training_set.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/learned/network_input.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/masks.h"

namespace exs2d::grounding::learned {
namespace {

bool Inside(const cv::Mat& mask, const cv::Point& p) {
  return !mask.empty() && p.x >= 0 && p.y >= 0 && p.x < mask.cols && p.y < mask.rows && mask.at<uint8_t>(p) != 0;
}

// The parsed object whose mask contains `p` (the smallest such object), or nullptr.
const ParsedObject* ObjectAt(const ParsedScene& scene, const cv::Point& p, bool pickable) {
  const ParsedObject* best = nullptr;
  for (const ParsedObject& object : scene.objects) {
    const domain::ObjectCategory c = object.object.category;
    const bool is_pickable = c == domain::ObjectCategory::kBlock || c == domain::ObjectCategory::kLetter ||
                             c == domain::ObjectCategory::kKitPiece;
    if (pickable != is_pickable || !Inside(object.mask, p)) continue;
    if (best == nullptr || cv::countNonZero(object.mask) < cv::countNonZero(best->mask)) best = &object;
  }
  return best;
}

}  // namespace

absl::Status AppendTrainingSet(const demos::DemoDataset& dataset, const ClassicalGrounder& detection,
                               const TrainingSetOptions& options, TrainingSet& set) {
  std::map<std::string, int> episodes_per_family;
  const std::vector<std::string> colors = detection.parser().ColorNames();
  const std::vector<std::string> labels = detection.parser().matcher().Labels();
  for (size_t e = 0; e < dataset.episodes().size(); ++e) {
    const demos::EpisodeSummary& summary = dataset.episodes()[e];
    if (!options.families.empty() &&
        std::find(options.families.begin(), options.families.end(), summary.family) == options.families.end()) {
      continue;
    }
    if (options.max_episodes_per_family > 0 && episodes_per_family[summary.family] >= options.max_episodes_per_family) {
      continue;
    }
    ++episodes_per_family[summary.family];
    ASSIGN_OR_RETURN(demos::DemoEpisode episode, dataset.ReadEpisode(e));
    const demos::WorkspaceBounds& w = episode.header.workspace;
    const WorkspaceBounds workspace = w;
    for (demos::DemoStep& step : episode.steps) {
      ++set.steps_read;
      const std::string where = absl::StrCat(episode.header.id, " step ", step.index);
      ASSIGN_OR_RETURN(Observation observation, ObservationFromDecoded(std::move(step.observation), where));
      GroundSubtaskRequest request;
      request.observation = observation;
      request.workspace = workspace;
      request.subtask = step.subtask;
      request.instruction = episode.header.instruction;
      request.refine = false;
      absl::StatusOr<GroundingResult> detected = detection.GroundSubtask(request);
      if (!detected.ok()) {
        ++set.skipped[absl::StrCat("detection: ", absl::StatusCodeToString(detected.status().code()))];
        continue;
      }
      ASSIGN_OR_RETURN(std::shared_ptr<const ParsedScene> parsed, detection.ParseScene(observation, workspace));
      const HeightmapGeometry& g = parsed->heightmap.geometry;
      const cv::Point2d pick_px = g.WorldToPixelCenter(step.pick.position_m.x(), step.pick.position_m.y());
      const cv::Point2d place_px = g.WorldToPixelCenter(step.place.position_m.x(), step.place.position_m.y());
      const cv::Point pick_cell(static_cast<int>(std::lround(pick_px.x)), static_cast<int>(std::lround(pick_px.y)));
      const cv::Point place_cell(static_cast<int>(std::lround(place_px.x)), static_cast<int>(std::lround(place_px.y)));
      if (!g.Contains(pick_cell) || !g.Contains(place_cell)) {
        ++set.skipped["demonstrated pick or place outside the workspace grid"];
        continue;
      }
      cv::Mat pick_mask = detected->pick_mask;
      if (!Inside(pick_mask, pick_cell)) {
        const ParsedObject* object = ObjectAt(*parsed, pick_cell, /*pickable=*/true);
        if (object == nullptr) {
          ++set.skipped["no perceived object under the demonstrated pick"];
          continue;
        }
        pick_mask = object->mask;
      }
      cv::Mat target_mask = detected->place_mask;
      if (!Inside(target_mask, place_cell)) {
        const ParsedObject* object = ObjectAt(*parsed, place_cell, /*pickable=*/false);
        if (object == nullptr) object = ObjectAt(*parsed, place_cell, /*pickable=*/true);  // Stacking on a block.
        if (object == nullptr) {
          ++set.skipped["no perceived target under the demonstrated place"];
          continue;
        }
        target_mask = object->mask;
      }
      ASSIGN_OR_RETURN(SceneStack scene, MakeSceneStack(parsed->heightmap, pick_mask, target_mask));
      const double pixel = g.pixel_size_m();
      ASSIGN_OR_RETURN(SceneStack fixed, MakeSceneStack(parsed->heightmap,
                                                        FixedSquareAround(pick_mask, options.fixed_mask_size_m, pixel),
                                                        FixedSquareAround(target_mask, options.fixed_mask_size_m, pixel)));
      TrainingSample sample;
      sample.stack = torch::cat({scene.full, fixed.full.narrow(0, 4, 2)}, 0);
      sample.rows = scene.rows;
      sample.cols = scene.cols;
      sample.subtask = step.subtask;
      sample.subtask.pick = CompleteObjectRef(sample.subtask.pick, colors, labels);
      sample.subtask.target = CompleteObjectRef(sample.subtask.target, colors, labels);
      sample.pick_row = static_cast<float>(pick_px.y);
      sample.pick_col = static_cast<float>(pick_px.x);
      sample.place_row = static_cast<float>(place_px.y);
      sample.place_col = static_cast<float>(place_px.x);
      const double turn = std::remainder(step.place.yaw_rad - step.pick.yaw_rad, 2.0 * M_PI);
      const int bins = options.rotations;
      sample.rotation_bin = ((static_cast<int>(std::lround(turn / (2.0 * M_PI / bins))) % bins) + bins) % bins;
      sample.family = episode.header.family;
      sample.episode = episode.header.id;
      sample.step = step.index;
      ++set.samples_per_family[sample.family];
      set.samples.push_back(std::move(sample));
    }
  }
  return absl::OkStatus();
}

absl::Status AssignTokens(const SubtaskVocabulary& vocabulary, std::vector<TrainingSample>& samples) {
  for (TrainingSample& sample : samples) {
    ASSIGN_OR_RETURN(sample.tokens, vocabulary.Encode(sample.subtask));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::grounding::learned
