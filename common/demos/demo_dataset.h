// Reads a single-arm demonstration dataset in the exs2d-demos format (common/demos/README.md), as written by
// DemoWriter: the dataset's facts and episode list at Open, one episode's steps with decoded images on
// ReadEpisode. Every read is checked as CheckDataset checks it (dataset_check.h), so a trainer never sees a
// damaged step.
//
//   ASSIGN_OR_RETURN(DemoDataset dataset, DemoDataset::Open("/data/demos"));
//   for (size_t i = 0; i < dataset.episodes().size(); ++i) {
//     ASSIGN_OR_RETURN(DemoEpisode episode, dataset.ReadEpisode(i));
//     for (const DemoStep& step : episode.steps) Train(step.observation, step.subtask, step.pick, step.place);
//   }
//
// Each step's observation: colour CV_8UC3 RGB, depth CV_32FC1 meters (0 = invalid, 0.1 mm steps), the
// episode's intrinsics and camera_in_world, the step's capture_time, the episode's cell_id (world_id empty).
//
// Status codes (messages name the file relative to the dataset folder, the line, and the key):
// NOT_FOUND for a missing file (dataset.json included: a dataset whose writer never closed it); DATA_LOSS for
// a file whose size or FNV-1a 64 checksum differs from steps.jsonl, a PNG that does not decode (truncated,
// corrupt), an image of the wrong type; INVALID_ARGUMENT for bad metadata: not JSON, a missing key, a wrong
// type, a non-finite number, an unknown format name or version, an image size that is not the intrinsics',
// counts that disagree (dataset.json's episodes and steps, episodes.jsonl's steps against steps.jsonl's
// lines), step indices out of order, an episode.json that contradicts its episodes.jsonl line;
// OUT_OF_RANGE for an episode index past the end.
// Thread-safety: const methods may be called concurrently (a data loader's worker threads).
#ifndef EXS2D_COMMON_DEMOS_DEMO_DATASET_H_
#define EXS2D_COMMON_DEMOS_DEMO_DATASET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/demos/demo_types.h"

namespace exs2d::demos {

class DemoDataset final {
 public:
  // Reads and checks dataset.json and episodes.jsonl (not the episode folders).
  static absl::StatusOr<DemoDataset> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  const DatasetInfo& info() const { return info_; }
  int64_t total_steps() const { return total_steps_; }
  const std::vector<EpisodeSummary>& episodes() const { return episodes_; }

  // Reads and checks episode `index` (episode.json, steps.jsonl, every image).
  absl::StatusOr<DemoEpisode> ReadEpisode(size_t index) const;

 private:
  DemoDataset() = default;

  std::string dir_;
  DatasetInfo info_;
  int64_t total_steps_ = 0;
  std::vector<EpisodeSummary> episodes_;
};

}  // namespace exs2d::demos

#endif  // EXS2D_COMMON_DEMOS_DEMO_DATASET_H_
