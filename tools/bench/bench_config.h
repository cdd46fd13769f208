// Bench configurations: the named ways an episode is run (issue 8, docs/architecture.md §6). A configuration
// is a plain description of the ExecuteTask options (execution mode, allocation mode, mask mode, precedence
// inference); the gRPC client (episode_client.h) maps it onto the proto, so nothing here depends on generated
// code.
//
// Main modes (Table I): "sequential" (single-arm baseline), "dual_paper_greedy" (ExS2D as published),
// "dual_optimal" (ours). Ablations (Table II), applied to a base dual configuration: "no_mask" (mask NONE),
// "fixed_mask" (mask FIXED), "no_precedence" (allocation NO_PRECEDENCE), "fixed_allocation" (allocation
// FIXED), "infer_precedence" (the base with the subtask generator's precedence reasoner switched on).
//
// The allocation and mask modes are the coordinator's and the grounder's own enums, and their names the ones
// defined once there (coordinator::AllocationModeName, grounding::MaskModeName): the bench reports a mode by
// the name the services use.
//
// Thread-safety: plain values and pure functions. Errors: INVALID_ARGUMENT naming the flag and the bad name.
#ifndef EXS2D_TOOLS_BENCH_BENCH_CONFIG_H_
#define EXS2D_TOOLS_BENCH_BENCH_CONFIG_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/coordinator/scheduling/schedule.h"
#include "services/grounding/grounder.h"

namespace exs2d::bench {

enum class ExecutionMode { kDual, kSequential };
using AllocationMode = coordinator::AllocationMode;
using MaskMode = grounding::MaskMode;

// Which table of the report a configuration belongs to.
enum class ConfigRole { kMainMode, kAblation };

struct BenchConfig {
  std::string name;   // "dual_optimal", "no_mask", ...
  std::string label;  // Human-readable, for tables and the chart legend.
  ConfigRole role = ConfigRole::kMainMode;
  ExecutionMode mode = ExecutionMode::kDual;
  AllocationMode allocation = AllocationMode::kOptimal;
  MaskMode mask = MaskMode::kAdaptive;
  bool infer_precedence = false;
};

inline constexpr absl::string_view kSequential = "sequential";
inline constexpr absl::string_view kDualPaperGreedy = "dual_paper_greedy";
inline constexpr absl::string_view kDualOptimal = "dual_optimal";

// Names accepted by MainModes / Ablations, in report order.
std::vector<std::string> MainModeNames();
std::vector<std::string> AblationNames();

// Parses a comma-separated list of main modes. Accepts the names above and the spellings of the issue
// ("dual paper_greedy", "dual:optimal", "single"). Empty list → INVALID_ARGUMENT. Duplicates are dropped.
absl::StatusOr<std::vector<BenchConfig>> ParseMainModes(absl::string_view list);

// Parses a comma-separated list of ablations ("" → none, "table2" → the four of the paper's Table II, "all" →
// every ablation). `base` is the dual configuration the mask and precedence-inference ablations start from
// ("dual_optimal" or "dual_paper_greedy").
absl::StatusOr<std::vector<BenchConfig>> ParseAblations(absl::string_view list, absl::string_view base);

// Lower-case name used in JSON ("dual", "sequential"); the allocation and mask modes are named by
// coordinator::AllocationModeName and grounding::MaskModeName ("paper_greedy", "adaptive", ...).
std::string ExecutionModeName(ExecutionMode mode);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_BENCH_CONFIG_H_
