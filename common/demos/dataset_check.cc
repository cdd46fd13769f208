#include "common/demos/dataset_check.h"

#include <set>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_dataset.h"
#include "common/status/status_macros.h"

namespace exs2d::demos {

absl::StatusOr<DatasetCheckSummary> CheckDataset(const std::string& dir) {
  ASSIGN_OR_RETURN(DemoDataset dataset, DemoDataset::Open(dir));
  DatasetCheckSummary summary;
  for (size_t i = 0; i < dataset.episodes().size(); ++i) {
    ASSIGN_OR_RETURN(DemoEpisode episode, dataset.ReadEpisode(i));
    std::set<std::string> done;
    for (const DemoStep& step : episode.steps) {
      const std::string where = absl::StrCat(episode.header.id, "/steps.jsonl line ", step.index + 1);
      for (size_t p = 0; p < step.subtask.predecessors.size(); ++p) {
        if (done.count(step.subtask.predecessors[p]) == 0) {
          return absl::InvalidArgumentError(absl::StrCat(where, ": subtask.predecessors[", p, "]: \"",
                                                         step.subtask.predecessors[p],
                                                         "\" is not the subtask of an earlier step"));
        }
      }
      if (!done.insert(step.subtask.id).second) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": subtask.id: \"", step.subtask.id, "\" repeats in the episode"));
      }
    }
    ++summary.episodes;
    summary.steps += static_cast<int64_t>(episode.steps.size());
    ++summary.episodes_per_family[episode.header.family];
  }
  return summary;
}

}  // namespace exs2d::demos
