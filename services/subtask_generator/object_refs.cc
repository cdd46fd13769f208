#include "services/subtask_generator/object_refs.h"

#include <cctype>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::subtask {

std::string NormalizeLabel(const std::string& label) {
  std::string text = absl::AsciiStrToLower(absl::StripAsciiWhitespace(label));
  if (absl::StartsWith(text, "letter ")) text = std::string(absl::StripAsciiWhitespace(text.substr(7)));
  if (text.size() == 1 && std::isalpha(static_cast<unsigned char>(text[0]))) {
    return absl::AsciiStrToUpper(text);
  }
  return text;
}

std::string DescribeObject(const domain::SceneObject& object) {
  const std::string label = NormalizeLabel(object.label);
  std::vector<std::string> words;
  if (!object.color.empty()) words.push_back(absl::AsciiStrToLower(object.color));
  switch (object.category) {
    case domain::ObjectCategory::kLetter:
      words.push_back("letter");
      if (!label.empty()) words.push_back(label);
      break;
    case domain::ObjectCategory::kKitPiece:
      words.push_back(label.empty() ? "piece" : label);
      break;
    case domain::ObjectCategory::kKitHole:
      if (!label.empty()) words.push_back(label);
      words.push_back("hole");
      break;
    case domain::ObjectCategory::kUnknown:
      words.push_back(label.empty() ? "object" : label);
      break;
    default:
      if (!label.empty()) words.push_back(label);
      words.push_back(std::string(domain::CategoryName(object.category)));
      break;
  }
  return absl::StrJoin(words, " ");
}

domain::ObjectRef MakeObjectRef(const domain::SceneObject& object) {
  domain::ObjectRef ref;
  ref.object_id = object.id;
  ref.category = object.category;
  ref.color = absl::AsciiStrToLower(object.color);
  ref.label = NormalizeLabel(object.label);
  ref.description = DescribeObject(object);
  return ref;
}

}  // namespace exs2d::subtask
