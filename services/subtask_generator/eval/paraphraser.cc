#include "services/subtask_generator/eval/paraphraser.h"

#include <map>
#include <random>
#include <vector>

#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace exs2d::subtask {
namespace {

const std::map<std::string, std::vector<std::string>>& Synonyms() {
  static const auto* const kMap = new std::map<std::string, std::vector<std::string>>{
      {"put", {"put", "place", "move", "set"}},
      {"place", {"place", "put", "set"}},
      {"block", {"block", "cube"}},
      {"blocks", {"blocks", "cubes"}},
      {"zone", {"zone", "area", "region"}},
      {"color", {"color", "colour"}},
      {"colors", {"colors", "colours"}},
      {"gray", {"gray", "grey"}},
      {"hole", {"hole", "slot"}},
      {"holes", {"holes", "slots"}},
      {"every", {"every", "each"}},
      {"into", {"into", "in"}},
      {"in", {"in", "into"}},
      {"stack", {"stack", "pile"}},
      {"bowls", {"bowls", "cups"}},
      {"bowl", {"bowl", "cup"}},
      {"letters", {"letters", "characters"}},
      {"letter", {"letter", "character"}},
      {"tower", {"tower", "stack"}},
      {"matching", {"matching", "corresponding"}},
      {"shapes", {"shapes", "pieces"}},
      {"piece", {"piece", "shape"}},
  };
  return *kMap;
}

const std::vector<std::string>& Prefixes() {
  static const auto* const kList =
      new std::vector<std::string>{"", "please ", "could you ", "robot, ", "now ", "I want you to "};
  return *kList;
}

}  // namespace

std::string Paraphrase(const std::string& instruction, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<std::string> words = absl::StrSplit(instruction, ' ', absl::SkipEmpty());
  for (std::string& word : words) {
    const auto synonyms = Synonyms().find(word);
    if (synonyms == Synonyms().end()) continue;
    word = synonyms->second[random() % synonyms->second.size()];
  }
  std::string text = Prefixes()[random() % Prefixes().size()] + absl::StrJoin(words, " ");
  if (random() % 2 == 0) text += ".";
  return text;
}

}  // namespace exs2d::subtask
