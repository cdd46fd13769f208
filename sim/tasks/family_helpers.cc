#include "sim/tasks/family_helpers.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status/status_macros.h"
#include "sim/tasks/object_factory.h"

namespace exs2d::sim::tasks {

absl::StatusOr<Episode> StartEpisode(absl::string_view family, const GenerateOptions& options) {
  RETURN_IF_ERROR(ValidateWorkspace(options.workspace));
  Episode episode;
  episode.family = std::string(family);
  episode.seed = options.seed;
  episode.split = options.split;
  episode.workspace = options.workspace;
  return episode;
}

SeededRandom EpisodeRandom(absl::string_view family, const GenerateOptions& options) {
  return SeededRandom(options.seed, absl::StrCat(family, "/", SplitName(options.split)));
}

std::string ChooseInstruction(const std::vector<std::string>& phrasings, SeededRandom& random,
                              Episode& episode) {
  episode.instruction_template = random.UniformInt(0, static_cast<int>(phrasings.size()) - 1);
  return phrasings[episode.instruction_template];
}

std::string SubtaskId(int index) { return absl::StrCat("s", index + 1); }

domain::Subtask MakeSubtask(int index, std::string text, const TaskObject& pick, const TaskObject& target,
                            std::vector<std::string> predecessors) {
  domain::Subtask subtask;
  subtask.id = SubtaskId(index);
  subtask.text = std::move(text);
  subtask.pick = ObjectRefOf(pick);
  subtask.target = ObjectRefOf(target);
  subtask.predecessors = std::move(predecessors);
  return subtask;
}

absl::Status WorkspaceTooSmall(absl::string_view family, const Workspace& workspace, absl::string_view what) {
  return absl::InvalidArgumentError(
      absl::StrFormat("workspace (%.3f x %.3f m) cannot hold the smallest %s scene (%s) without overlaps",
                      workspace.x_max_m - workspace.x_min_m, workspace.y_max_m - workspace.y_min_m,
                      std::string(family), std::string(what)));
}

}  // namespace exs2d::sim::tasks
