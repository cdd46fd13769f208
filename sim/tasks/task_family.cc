#include "sim/tasks/task_family.h"

#include "absl/strings/str_cat.h"

namespace exs2d::sim::tasks {

absl::StatusOr<EpisodeEvaluation> TaskFamily::Evaluate(const Episode& episode,
                                                       const ObjectPoseMap& final_poses) const {
  if (episode.family != name()) {
    return absl::InvalidArgumentError(absl::StrCat("episode.family \"", episode.family,
                                                   "\" does not belong to task family \"", name(), "\""));
  }
  return EvaluateEpisode(episode, final_poses);
}

}  // namespace exs2d::sim::tasks
