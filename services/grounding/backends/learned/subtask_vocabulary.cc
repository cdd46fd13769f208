#include "services/grounding/backends/learned/subtask_vocabulary.h"

#include <algorithm>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace exs2d::grounding::learned {
namespace {

void AddRefTokens(absl::string_view role, const domain::ObjectRef& ref, bool with_location,
                  std::vector<std::string>& out) {
  if (ref.category != domain::ObjectCategory::kUnknown) {
    out.push_back(absl::StrCat(role, ".category=", domain::CategoryName(ref.category)));
  }
  if (!ref.color.empty()) out.push_back(absl::StrCat(role, ".color=", absl::AsciiStrToLower(ref.color)));
  if (!ref.label.empty()) out.push_back(absl::StrCat(role, ".label=", absl::AsciiStrToUpper(ref.label)));
  if (!with_location) return;
  for (absl::string_view word : absl::StrSplit(absl::AsciiStrToLower(ref.description), ' ', absl::SkipEmpty())) {
    for (absl::string_view location : {"left", "right", "top", "bottom", "middle"}) {
      if (word == location) {
        out.push_back(absl::StrCat(role, ".location=", location));
        return;
      }
    }
  }
}

}  // namespace

std::vector<std::string> SubtaskTokens(const domain::Subtask& subtask) {
  std::vector<std::string> tokens;
  AddRefTokens("pick", subtask.pick, /*with_location=*/false, tokens);
  AddRefTokens("target", subtask.target, /*with_location=*/true, tokens);
  return tokens;
}

absl::StatusOr<SubtaskVocabulary> SubtaskVocabulary::FromTokens(const std::vector<std::string>& tokens) {
  SubtaskVocabulary vocabulary;
  for (const std::string& token : tokens) {
    if (token.empty()) return absl::InvalidArgumentError("vocabulary: empty token");
    if (!vocabulary.ids_.emplace(token, static_cast<int64_t>(vocabulary.tokens_.size()) + 1).second) {
      return absl::InvalidArgumentError(absl::StrCat("vocabulary: duplicate token \"", token, "\""));
    }
    vocabulary.tokens_.push_back(token);
  }
  return vocabulary;
}

SubtaskVocabulary SubtaskVocabulary::Build(const std::vector<domain::Subtask>& subtasks) {
  std::set<std::string> all;
  for (const domain::Subtask& subtask : subtasks) {
    for (std::string& token : SubtaskTokens(subtask)) all.insert(std::move(token));
  }
  return *FromTokens(std::vector<std::string>(all.begin(), all.end()));
}

absl::StatusOr<std::vector<int64_t>> SubtaskVocabulary::Encode(const domain::Subtask& subtask) const {
  const std::vector<std::string> tokens = SubtaskTokens(subtask);
  if (tokens.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("subtask \"", subtask.id, "\": names no category, colour or label"));
  }
  std::vector<int64_t> ids(kMaxTokens, 0);
  for (size_t i = 0; i < tokens.size() && i < ids.size(); ++i) {
    auto it = ids_.find(tokens[i]);
    if (it == ids_.end()) {
      return absl::FailedPreconditionError(
          absl::StrCat("subtask \"", subtask.id, "\": the learned model was not taught \"", tokens[i],
                       "\" (it knows: ", absl::StrJoin(tokens_, ", "), ")"));
    }
    ids[i] = it->second;
  }
  return ids;
}

absl::StatusOr<std::vector<int64_t>> SubtaskVocabulary::EncodeForMasks(const domain::Subtask& subtask,
                                                                       std::vector<std::string>& untaught) const {
  const std::vector<std::string> tokens = SubtaskTokens(subtask);
  std::vector<int64_t> ids(kMaxTokens, 0);
  size_t next = 0;
  for (const std::string& token : tokens) {
    auto it = ids_.find(token);
    if (it == ids_.end()) {
      if (absl::StrContains(token, ".category=")) {
        return absl::FailedPreconditionError(absl::StrCat("subtask \"", subtask.id,
                                                          "\": the learned model was not taught \"", token, "\""));
      }
      untaught.push_back(token);
      continue;
    }
    if (next < ids.size()) ids[next++] = it->second;
  }
  if (next == 0) {
    return absl::FailedPreconditionError(absl::StrCat("subtask \"", subtask.id,
                                                      "\": the learned model knows none of its words"));
  }
  return ids;
}

}  // namespace exs2d::grounding::learned
