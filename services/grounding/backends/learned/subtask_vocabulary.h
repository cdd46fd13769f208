// The learned agent's conditioning vocabulary: a subtask becomes a short list of field tokens
// ("pick.category=block", "pick.color=red", "target.category=zone", "target.color=blue",
// "target.label=E", "target.location=left"), and each token an id into the network's embedding table. The
// vocabulary is built from the training demonstrations and saved inside the model file, so a served model
// knows exactly which words it was taught.
//
// Only the structured fields are used (after grounding's CompleteObjectRef has filled them from the
// description): free text carries filler words that would make the embedding depend on phrasing. A token
// the model was never taught is refused (FAILED_PRECONDITION naming it), never silently dropped: the network
// cannot know what it means.
//
// Thread-safety: immutable after construction.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_SUBTASK_VOCABULARY_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_SUBTASK_VOCABULARY_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/domain/subtask.h"

namespace exs2d::grounding::learned {

// The tokens of a subtask, in a fixed field order. Location words (left/right/top/bottom/middle) come from
// the target's description.
std::vector<std::string> SubtaskTokens(const domain::Subtask& subtask);

class SubtaskVocabulary {
 public:
  static constexpr int kMaxTokens = 8;  // Tokens per subtask (SubtaskTokens yields at most 7).

  SubtaskVocabulary() = default;
  // Ids 1..n in the given order (0 is padding). INVALID_ARGUMENT for an empty or duplicate token.
  static absl::StatusOr<SubtaskVocabulary> FromTokens(const std::vector<std::string>& tokens);
  // Every token of every subtask, sorted (deterministic ids).
  static SubtaskVocabulary Build(const std::vector<domain::Subtask>& subtasks);

  int size() const { return static_cast<int>(tokens_.size()) + 1; }  // Including padding.
  const std::vector<std::string>& tokens() const { return tokens_; }
  // kMaxTokens ids, zero-padded. FAILED_PRECONDITION naming the first token the vocabulary lacks.
  absl::StatusOr<std::vector<int64_t>> Encode(const domain::Subtask& subtask) const;
  // For mask-guided grounding: an attribute token the vocabulary lacks (a colour, label or location word the
  // demonstrations never showed, e.g. the evaluation split's unseen colours) is left out and listed in
  // `untaught`, because the detection stage that made the masks reads that word and the masks carry the
  // object's identity to the network. A category the model was never taught is still FAILED_PRECONDITION,
  // and so is a subtask none of whose tokens is known.
  absl::StatusOr<std::vector<int64_t>> EncodeForMasks(const domain::Subtask& subtask,
                                                      std::vector<std::string>& untaught) const;

 private:
  std::vector<std::string> tokens_;
  std::map<std::string, int64_t> ids_;
};

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_SUBTASK_VOCABULARY_H_
