// The exs2d-demos dataset checker (common/demos/README.md): reads a whole dataset the way a trainer would
// (DemoDataset::Open, then ReadEpisode for every episode) and also checks what spans steps: subtask ids
// unique within an episode, and every predecessor of a step's subtask done in an earlier step.
//
// Returns the counts on success, and otherwise the first problem found, naming the file (relative to the
// dataset folder), the line and the key; codes as DemoDataset's (demo_dataset.h).
// Thread-safety: pure function (reads files).
#ifndef EXS2D_COMMON_DEMOS_DATASET_CHECK_H_
#define EXS2D_COMMON_DEMOS_DATASET_CHECK_H_

#include <cstdint>
#include <map>
#include <string>

#include "absl/status/statusor.h"

namespace exs2d::demos {

struct DatasetCheckSummary {
  int episodes = 0;
  int64_t steps = 0;
  std::map<std::string, int> episodes_per_family;
};

absl::StatusOr<DatasetCheckSummary> CheckDataset(const std::string& dir);

}  // namespace exs2d::demos

#endif  // EXS2D_COMMON_DEMOS_DATASET_CHECK_H_
