#include "services/subtask_generator/eval/token_accuracy.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <utility>

namespace exs2d::subtask {
namespace {

std::string NormalizedText(const std::string& text) {
  std::string joined;
  for (const std::string& token : TextTokens(text)) {
    if (!joined.empty()) joined.push_back(' ');
    joined += token;
  }
  return joined;
}

std::vector<const domain::Subtask*> CanonicalOrder(const std::vector<domain::Subtask>& subtasks) {
  std::map<std::string, const domain::Subtask*> by_id;
  for (const domain::Subtask& subtask : subtasks) by_id.emplace(subtask.id, &subtask);
  std::vector<const domain::Subtask*> order;
  const auto levels = domain::ComputeLevels(subtasks);
  if (!levels.ok()) {
    for (const domain::Subtask& subtask : subtasks) order.push_back(&subtask);
    return order;
  }
  for (const std::vector<std::string>& level : *levels) {
    std::vector<const domain::Subtask*> members;
    for (const std::string& id : level) members.push_back(by_id.at(id));
    std::stable_sort(members.begin(), members.end(), [](const domain::Subtask* a, const domain::Subtask* b) {
      return NormalizedText(a->text) < NormalizedText(b->text);
    });
    order.insert(order.end(), members.begin(), members.end());
  }
  return order;
}

std::set<std::pair<std::string, std::string>> Placements(const std::vector<domain::Subtask>& subtasks) {
  std::set<std::pair<std::string, std::string>> pairs;
  for (const domain::Subtask& subtask : subtasks) pairs.emplace(subtask.pick.object_id, subtask.target.object_id);
  return pairs;
}

std::set<std::pair<std::string, std::string>> PrecedenceEdges(const std::vector<domain::Subtask>& subtasks) {
  std::map<std::string, std::string> picked_by;
  for (const domain::Subtask& subtask : subtasks) picked_by[subtask.id] = subtask.pick.object_id;
  std::set<std::pair<std::string, std::string>> edges;
  for (const domain::Subtask& subtask : subtasks) {
    for (const std::string& predecessor : subtask.predecessors) {
      const auto found = picked_by.find(predecessor);
      edges.emplace(subtask.pick.object_id, found == picked_by.end() ? "?" + predecessor : found->second);
    }
  }
  return edges;
}

}  // namespace

std::vector<std::string> TextTokens(const std::string& text) {
  std::vector<std::string> tokens;
  std::string current;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      current.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    } else if (!current.empty()) {
      tokens.push_back(std::move(current));
      current.clear();
    }
  }
  if (!current.empty()) tokens.push_back(std::move(current));
  return tokens;
}

std::vector<std::string> PlanTokens(const std::vector<domain::Subtask>& subtasks) {
  std::vector<std::string> tokens;
  for (const domain::Subtask* subtask : CanonicalOrder(subtasks)) {
    if (!tokens.empty()) tokens.emplace_back("|");
    for (std::string& token : TextTokens(subtask->text)) tokens.push_back(std::move(token));
  }
  return tokens;
}

int EditDistance(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<int> previous(b.size() + 1);
  std::vector<int> current(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) previous[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    current[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

PlanComparison ComparePlans(const std::vector<domain::Subtask>& generated,
                            const std::vector<domain::Subtask>& truth) {
  PlanComparison comparison;
  const std::vector<std::string> generated_tokens = PlanTokens(generated);
  const std::vector<std::string> truth_tokens = PlanTokens(truth);
  comparison.edits = EditDistance(generated_tokens, truth_tokens);
  comparison.truth_tokens = static_cast<int>(truth_tokens.size());
  comparison.generated_tokens = static_cast<int>(generated_tokens.size());
  comparison.token_accuracy =
      truth_tokens.empty() ? (generated_tokens.empty() ? 1.0 : 0.0)
                           : std::max(0.0, 1.0 - static_cast<double>(comparison.edits) / truth_tokens.size());
  comparison.placements_exact = Placements(generated) == Placements(truth);
  comparison.precedence_exact = PrecedenceEdges(generated) == PrecedenceEdges(truth);
  return comparison;
}

}  // namespace exs2d::subtask
