// Ravens / CLIPort Tableau colour palette and the CLIPort colour split (reference/ravens-cliport-tasks.md
// §2.0). TRAIN and EVAL overlap in blue, red and green exactly as in CLIPort; the other colours are
// split-specific.
//
// Thread-safety: immutable tables, safe from any thread.
#ifndef EXS2D_SIM_TASKS_PALETTE_H_
#define EXS2D_SIM_TASKS_PALETTE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/tasks/episode.h"

namespace exs2d::sim::tasks {

// Every palette colour name: blue red green orange yellow purple pink cyan brown gray white.
const std::vector<std::string>& PaletteColorNames();

// RGB of a palette colour; INVALID_ARGUMENT for a name outside the palette.
absl::StatusOr<Rgb> PaletteRgb(absl::string_view name);

// CLIPort TRAIN_COLORS = blue red green yellow brown gray cyan; EVAL_COLORS = blue red green orange purple
// pink white (same order as CLIPort's lists).
const std::vector<std::string>& ColorsForSplit(Split split);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_PALETTE_H_
