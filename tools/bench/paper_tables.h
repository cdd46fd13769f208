// The ExS2D paper's published figures (arXiv 2606.19897, Tables I and II; /work/shared/reference/
// paper-tables.md), for the rows the bench's report and few-shot table print beside ours.
//
// The paper's scenes (Ravens/PyBullet), models (trained CLIPort, fine-tuned Qwen2.5-VL-7B) and code are its
// own; ours are the MuJoCo families of docs/architecture.md §5 run through our services, so a side-by-side figure compares
// like tasks, not identical experiments (kPaperComparisonNote says so wherever they stand together).
//
// Units: SR 0-100 (the paper's: mean partial-credit reward x 100), Steps in rounds, Cost in the paper's own
// units (it does not state them). A value < 0 means the paper prints none. Thread-safety: constants.
#ifndef EXS2D_TOOLS_BENCH_PAPER_TABLES_H_
#define EXS2D_TOOLS_BENCH_PAPER_TABLES_H_

#include <array>
#include <cstddef>
#include <string_view>

namespace exs2d::bench {

inline constexpr const char* kPaperComparisonNote =
    "The paper's rows are its published figures (arXiv 2606.19897): its scenes (Ravens/PyBullet), models "
    "(trained CLIPort, fine-tuned Qwen2.5-VL-7B) and code are its own; ours are the docs/architecture.md §5 MuJoCo "
    "families run through our services with the grounder named above, so the comparison is of like tasks, "
    "not of identical experiments.";

// One row of the paper's Table I: SR / Steps per family, in the order (a) stack-blocks-in-zone,
// (b) blocks-in-bowls, (c) symmetric-letters, (d) assemble-kit, then the macro figures the table prints.
struct PaperTableOneRow {
  const char* method;
  std::array<double, 4> sr;
  std::array<double, 4> steps;
  double macro_sr;
  double macro_steps;
};

inline constexpr std::array<const char*, 4> kPaperFamilies = {"stack-blocks-in-zone", "blocks-in-bowls",
                                                              "symmetric-letters", "assemble-kit"};

// (The CLIPort macro Steps 6.27 is what the table prints; its per-task Steps average to 7.32.)
inline constexpr std::array<PaperTableOneRow, 4> kPaperTableOne = {{
    {"CLIPort, single arm (paper)", {87.82, 91.25, 80.01, 95.21}, {7.25, 7.23, 7.01, 7.80}, 88.57, 6.27},
    {"LLM+MAP (paper)", {43.49, 87.58, 71.25, 78.55}, {4.12, 3.21, 3.82, 2.58}, 70.22, 3.43},
    {"RoCo (paper)", {48.02, 88.57, 73.74, 84.78}, {4.01, 3.25, 3.41, 2.48}, 73.78, 3.29},
    {"ExS2D (paper)", {85.28, 92.01, 78.89, 93.25}, {3.11, 3.12, 2.87, 2.35}, 87.36, 2.86},
}};

// Index of `family` in kPaperFamilies, or -1.
inline int PaperFamilyIndex(const std::string_view family) {
  for (size_t i = 0; i < kPaperFamilies.size(); ++i) {
    if (family == kPaperFamilies[i]) return static_cast<int>(i);
  }
  return -1;
}

// The paper's Table II, keyed by our configuration names ("oracle" is the "with oracle (perfect upstream
// predictions)" row, our --oracle_from run).
struct PaperTableTwoRow {
  const char* config;
  const char* variant;
  double sr;
  double cost;  // < 0: the paper prints none.
};

inline constexpr std::array<PaperTableTwoRow, 6> kPaperTableTwo = {{
    {"no_mask", "SA-Map without mask", 70.21, -1},
    {"fixed_mask", "SA-Map fixed mask", 78.21, -1},
    {"no_precedence", "P-DCoord without precedence reasoning", 63.09, 2.24},
    {"fixed_allocation", "P-DCoord fixed allocation", 80.21, 3.58},
    {"full", "full model (ExS2D)", 87.36, 2.02},
    {"oracle", "with oracle (perfect upstream predictions)", 92.57, -1},
}};

// The paper's Table II row for a configuration name ("full" for the ablation base), or nullptr.
inline const PaperTableTwoRow* PaperTableTwoFor(const std::string_view config) {
  for (const PaperTableTwoRow& row : kPaperTableTwo) {
    if (config == row.config) return &row;
  }
  return nullptr;
}

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_PAPER_TABLES_H_
