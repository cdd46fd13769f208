#include "tools/bench/bench_config.h"

#include <algorithm>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace exs2d::bench {
namespace {

BenchConfig Sequential() {
  return {std::string(kSequential),
          "single-arm (sequential)",
          ConfigRole::kMainMode,
          ExecutionMode::kSequential,
          AllocationMode::kSequential,
          MaskMode::kAdaptive,
          false};
}
BenchConfig DualPaperGreedy() {
  return {std::string(kDualPaperGreedy),
          "dual paper_greedy (ExS2D)",
          ConfigRole::kMainMode,
          ExecutionMode::kDual,
          AllocationMode::kPaperGreedy,
          MaskMode::kAdaptive,
          false};
}
BenchConfig DualOptimal() {
  return {std::string(kDualOptimal),
          "dual optimal (ours)",
          ConfigRole::kMainMode,
          ExecutionMode::kDual,
          AllocationMode::kOptimal,
          MaskMode::kAdaptive,
          false};
}

// "Dual paper_greedy", "dual:optimal", "dual-optimal" → "dual_optimal".
std::string Normalize(absl::string_view raw) {
  std::string name = absl::AsciiStrToLower(absl::StripAsciiWhitespace(raw));
  name = absl::StrReplaceAll(name, {{" ", "_"}, {":", "_"}, {"-", "_"}});
  while (name.find("__") != std::string::npos) name = absl::StrReplaceAll(name, {{"__", "_"}});
  return name;
}

void AddUnique(std::vector<BenchConfig>& configs, BenchConfig config) {
  for (const BenchConfig& c : configs) {
    if (c.name == config.name) return;
  }
  configs.push_back(std::move(config));
}

}  // namespace

std::vector<std::string> MainModeNames() {
  return {std::string(kSequential), std::string(kDualPaperGreedy), std::string(kDualOptimal)};
}

std::vector<std::string> AblationNames() {
  return {"no_mask", "fixed_mask", "no_precedence", "fixed_allocation", "infer_precedence"};
}

absl::StatusOr<std::vector<BenchConfig>> ParseMainModes(absl::string_view list) {
  std::vector<BenchConfig> configs;
  for (absl::string_view part : absl::StrSplit(list, ',', absl::SkipWhitespace())) {
    const std::string name = Normalize(part);
    if (name == "sequential" || name == "single" || name == "single_arm") {
      AddUnique(configs, Sequential());
    } else if (name == "dual_paper_greedy" || name == "paper_greedy") {
      AddUnique(configs, DualPaperGreedy());
    } else if (name == "dual_optimal" || name == "optimal" || name == "dual") {
      AddUnique(configs, DualOptimal());
    } else {
      return absl::InvalidArgumentError(absl::StrCat("--modes: unknown mode '", part, "' (expected one of ",
                                                     absl::StrJoin(MainModeNames(), ", "), ")"));
    }
  }
  if (configs.empty()) return absl::InvalidArgumentError("--modes: no mode given");
  return configs;
}

absl::StatusOr<std::vector<BenchConfig>> ParseAblations(absl::string_view list, absl::string_view base) {
  const std::string base_name = Normalize(base);
  BenchConfig base_config;
  if (base_name == kDualOptimal) {
    base_config = DualOptimal();
  } else if (base_name == kDualPaperGreedy) {
    base_config = DualPaperGreedy();
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("--ablation_base: '", base, "' is not a dual mode (dual_optimal or dual_paper_greedy)"));
  }
  const std::string base_allocation(coordinator::AllocationModeName(base_config.allocation));
  const std::vector<std::string> known = AblationNames();
  std::vector<BenchConfig> configs;
  std::vector<std::string> names;
  for (absl::string_view part : absl::StrSplit(list, ',', absl::SkipWhitespace())) {
    const std::string name = Normalize(part);
    if (name == "none") continue;
    if (name == "table2") {
      for (const char* n : {"no_mask", "fixed_mask", "no_precedence", "fixed_allocation"}) names.push_back(n);
    } else if (name == "all") {
      names.insert(names.end(), known.begin(), known.end());
    } else if (std::find(known.begin(), known.end(), name) != known.end()) {
      names.push_back(name);
    } else {
      return absl::InvalidArgumentError(absl::StrCat("--ablations: unknown ablation '", part, "' (expected ",
                                                     absl::StrJoin(AblationNames(), ", "),
                                                     ", table2 or all)"));
    }
  }
  for (const std::string& name : names) {
    BenchConfig config = base_config;
    config.role = ConfigRole::kAblation;
    config.name = name;
    if (name == "no_mask") {
      config.mask = MaskMode::kNone;
      config.label = absl::StrCat("no mask (mask NONE, ", base_allocation, ")");
    } else if (name == "fixed_mask") {
      config.mask = MaskMode::kFixed;
      config.label = absl::StrCat("fixed mask (mask FIXED, ", base_allocation, ")");
    } else if (name == "no_precedence") {
      config.allocation = AllocationMode::kNoPrecedence;
      config.label = "no precedence reasoning (allocation NO_PRECEDENCE)";
    } else if (name == "fixed_allocation") {
      config.allocation = AllocationMode::kFixed;
      config.label = "fixed allocation (allocation FIXED)";
    } else {
      config.infer_precedence = true;
      config.label = absl::StrCat("inferred precedence (infer_precedence true, ", base_allocation, ")");
    }
    AddUnique(configs, std::move(config));
  }
  return configs;
}

std::string ExecutionModeName(ExecutionMode mode) {
  return mode == ExecutionMode::kDual ? "dual" : "sequential";
}

}  // namespace exs2d::bench
