// Token accuracy of a generated plan against the ground truth (the paper's subtask-generation metric), made
// precise:
//
// 1. Canonical order. Each plan is put in precedence order: Kahn levels L_1..L_K (domain::ComputeLevels), and
//    within a level by subtask text. Subtasks of one level may run in any order, so that order is not part of
//    the plan; a chain keeps its order (family (a) stacking order counts).
// 2. Tokens. Each subtask text is lower-cased and split into words (letters and digits); the plan's sequence
//    is the subtasks' words in canonical order with a "|" token between subtasks.
// 3. Accuracy. edits = word-level Levenshtein distance between the generated and the ground-truth sequences;
//    accuracy = max(0, 1 - edits / |truth tokens|). A missing plan (generation failed) has accuracy 0.
//    Corpus figures are micro-averaged (sum of edits over sum of truth tokens) and macro-averaged (mean of
//    per-episode accuracies).
//
// Besides tokens: `placements_exact` (the set of (pick id, target id) pairs is equal) and `precedence_exact`
// (the edge sets "subtask moving X waits for subtask moving Y", keyed by picked object, are equal).
//
// Pure functions, thread-safe.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_TOKEN_ACCURACY_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_TOKEN_ACCURACY_H_

#include <string>
#include <vector>

#include "common/domain/subtask.h"

namespace exs2d::subtask {

struct PlanComparison {
  int edits = 0;
  int truth_tokens = 0;
  int generated_tokens = 0;
  double token_accuracy = 0.0;
  bool placements_exact = false;
  bool precedence_exact = false;
};

// Lower-case words of `text`.
std::vector<std::string> TextTokens(const std::string& text);

// The plan's token sequence in canonical order (step 1 and 2 above). A plan whose DAG is invalid keeps its
// input order.
std::vector<std::string> PlanTokens(const std::vector<domain::Subtask>& subtasks);

// Word-level Levenshtein distance.
int EditDistance(const std::vector<std::string>& a, const std::vector<std::string>& b);

PlanComparison ComparePlans(const std::vector<domain::Subtask>& generated, const std::vector<domain::Subtask>& truth);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_TOKEN_ACCURACY_H_
