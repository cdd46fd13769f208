// Writes a single-arm demonstration dataset in the exs2d-demos format (common/demos/README.md): a folder per
// episode with PNG images and JSON-lines metadata. Used by the simulated cell's recorder (tools/demos) and by
// a real cell's kinesthetic recorder; nothing here knows about the simulator.
//
//   ASSIGN_OR_RETURN(std::unique_ptr<DemoWriter> writer, DemoWriter::Create("/data/demos", info));
//   RETURN_IF_ERROR(writer->BeginEpisode(header));
//   RETURN_IF_ERROR(writer->AddStep(step));            // once per step, index 0, 1, 2...
//   RETURN_IF_ERROR(writer->EndEpisode());
//   RETURN_IF_ERROR(writer->Close());                  // writes dataset.json last: only then is it valid
//
// Atomic finish: dataset.json is written at Close (to a temporary name, then renamed), so a dataset whose
// writer crashed or was never closed has no dataset.json and every reader refuses it. An episode folder is
// listed in episodes.jsonl only once EndEpisode has written its steps.
//
// Images: colour must be CV_8UC3 RGB, depth CV_32FC1 meters, both the episode's intrinsics' size. Depth is
// stored as 16-bit PNG in kDepthScaleM (0.1 mm) steps, rounded to the nearest; 0, NaN and infinities are
// stored as 0 (invalid), as common/image does. Intrinsics and camera pose of every step's observation must
// equal the episode header's.
//
// Status codes: ALREADY_EXISTS when `dir` is a non-empty folder; INVALID_ARGUMENT naming the field for bad
// input (an id that is not a plain name or repeats, a split other than the dataset's, non-finite numbers, a
// reward outside [0, 1], a step index out of order, an image of the wrong type or size, depth that is
// negative or over 6.5535 m, intrinsics or camera pose differing from the episode's); FAILED_PRECONDITION for
// calls out of order (AddStep outside an episode, an episode without steps, Close with an episode open, any
// call after Close); INTERNAL when a file cannot be written (the path and the OS error in the message).
// Thread-safety: not thread-safe; use one writer from one thread.
#ifndef EXS2D_COMMON_DEMOS_DEMO_WRITER_H_
#define EXS2D_COMMON_DEMOS_DEMO_WRITER_H_

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/demos/demo_types.h"

namespace exs2d::demos {

class DemoWriter final {
 public:
  // Creates `dir` (and its parents) or uses it when it exists and is empty.
  static absl::StatusOr<std::unique_ptr<DemoWriter>> Create(const std::string& dir, const DatasetInfo& info);

  DemoWriter(const DemoWriter&) = delete;
  DemoWriter& operator=(const DemoWriter&) = delete;

  absl::Status BeginEpisode(const EpisodeHeader& header);
  // Encodes and writes the step's images now; its metadata line is written by EndEpisode.
  absl::Status AddStep(const DemoStep& step);
  absl::Status EndEpisode();
  absl::Status Close();

  int episodes_written() const { return static_cast<int>(summaries_.size()); }
  int64_t steps_written() const { return steps_written_; }
  const std::string& dir() const { return dir_; }

 private:
  DemoWriter(std::string dir, DatasetInfo info) : dir_(std::move(dir)), info_(std::move(info)) {}

  std::string dir_;
  DatasetInfo info_;
  bool closed_ = false;
  bool in_episode_ = false;
  EpisodeHeader header_;
  std::vector<std::string> step_lines_;  // steps.jsonl lines of the open episode.
  std::optional<double> last_reward_after_;
  std::set<std::string> episode_ids_;
  std::vector<EpisodeSummary> summaries_;
  int64_t steps_written_ = 0;
};

}  // namespace exs2d::demos

#endif  // EXS2D_COMMON_DEMOS_DEMO_WRITER_H_
