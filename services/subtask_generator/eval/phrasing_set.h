// The phrasing evaluation set (issue 20 point 2): instructions a user might write over the simulated scenes
// of the four task families, each with its expected DAG (subtasks by pick and target id, their texts, and the
// precedence edges keyed by picked object) or an expected refusal (status code and the word the message must
// name). Stored as JSON lines under eval/phrasings/ (README there); scenes are generated from (family, seed,
// split) by sim/tasks, so the set needs no scene files.
//
// Scoring per case:
// - exact: a plan case is exact when the placements (set of pick -> target) and the edges are equal; a refusal
//   case when the backend refused with the expected code and the message names the word.
// - tokens: a plan case is ComparePlans' word-level edit distance against the expected texts (a failed
//   generation scores 0); a refusal case has 2 truth tokens ("refuse", word): 0 edits for the right refusal, 1
//   for a refusal with another code or without the word, 2 for a plan.
// Figures are micro-averaged per category and overall.
//
// Thread-safety: pure functions; Evaluate calls the backend sequentially.
// Errors: INVALID_ARGUMENT naming the line and field of a malformed case; NOT_FOUND for a missing file.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_PHRASING_SET_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_PHRASING_SET_H_

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/domain/scene.h"
#include "services/subtask_generator/subtask_backend.h"

namespace exs2d::subtask {

struct ExpectedSubtask {
  std::string pick;    // Scene object id.
  std::string target;  // Scene object id.
  std::string text;    // "put the red block in the red bowl"
};

struct PhrasingCase {
  std::string id;           // Unique, e.g. "bowls-quantities-03".
  std::string family;       // sim/tasks family name.
  std::string split;        // "train" or "eval".
  uint64_t seed = 0;
  std::string category;     // plain, synonyms, quantities, sequencing, relations, negation, filler, mismatches,
                            // nonsense.
  std::string instruction;
  // Either a plan ...
  std::vector<ExpectedSubtask> subtasks;
  std::vector<std::pair<std::string, std::string>> edges;  // (earlier pick id, later pick id)
  // ... or a refusal.
  bool refusal = false;
  absl::StatusCode refusal_code = absl::StatusCode::kOk;
  std::string refusal_names;  // A word the message must contain.
  std::string known_gap;      // Non-empty: a documented gap the backend is known to miss (still scored).
};

struct CaseResult {
  std::string id;
  bool exact = false;
  int edits = 0;
  int truth_tokens = 0;
  std::string detail;  // What came out, when not exact.
};

struct CategoryScore {
  int cases = 0;
  int exact = 0;
  long edits = 0;
  long truth_tokens = 0;
  double ExactRate() const { return cases == 0 ? 0.0 : static_cast<double>(exact) / cases; }
  double TokenAccuracy() const {
    return truth_tokens == 0 ? 0.0 : std::max(0.0, 1.0 - static_cast<double>(edits) / truth_tokens);
  }
};

struct PhrasingReport {
  std::map<std::string, CategoryScore> by_category;
  std::map<std::string, CategoryScore> by_family;
  CategoryScore overall;
  std::vector<CaseResult> results;  // One per case, in input order.
};

// Reads the JSON lines file at `path` (blank lines and lines starting with '#' are skipped).
absl::StatusOr<std::vector<PhrasingCase>> LoadPhrasingSet(const std::string& path);

// The case's scene: sim/tasks' ground-truth description of (family, seed, split).
absl::StatusOr<domain::SceneDescription> PhrasingScene(const PhrasingCase& phrasing_case);

// Runs `backend` on the case and scores it.
CaseResult EvaluateCase(SubtaskBackend& backend, const PhrasingCase& phrasing_case,
                        const domain::SceneDescription& scene);

// Every case; a case whose scene cannot be generated is an error.
absl::StatusOr<PhrasingReport> EvaluatePhrasingSet(SubtaskBackend& backend, const std::vector<PhrasingCase>& cases);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_PHRASING_SET_H_
