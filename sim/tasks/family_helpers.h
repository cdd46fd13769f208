// Small pieces shared by the four task families' Generate: option checks, seeded template choice, subtask
// construction. Internal to the tasks library.
//
// Thread-safety: pure functions.
#ifndef EXS2D_SIM_TASKS_FAMILY_HELPERS_H_
#define EXS2D_SIM_TASKS_FAMILY_HELPERS_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "common/domain/subtask.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/seeded_random.h"
#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

inline constexpr int kSceneAttempts = 30;
inline constexpr int kPerObjectAttempts = 400;

// A fresh episode with the family, seed, split and workspace filled in; INVALID_ARGUMENT for a bad workspace.
absl::StatusOr<Episode> StartEpisode(absl::string_view family, const GenerateOptions& options);

// The random stream of one episode: seeded by the seed, salted by family and split.
SeededRandom EpisodeRandom(absl::string_view family, const GenerateOptions& options);

// Picks one of the phrasings and records its index in the episode.
std::string ChooseInstruction(const std::vector<std::string>& phrasings, SeededRandom& random,
                              Episode& episode);

domain::Subtask MakeSubtask(int index, std::string text, const TaskObject& pick, const TaskObject& target,
                            std::vector<std::string> predecessors);

// "s1", "s2", ...
std::string SubtaskId(int index);

// The INVALID_ARGUMENT returned when even the smallest scene does not fit.
absl::Status WorkspaceTooSmall(absl::string_view family, const Workspace& workspace, absl::string_view what);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_FAMILY_HELPERS_H_
