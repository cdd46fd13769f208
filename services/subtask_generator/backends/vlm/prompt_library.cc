#include "services/subtask_generator/backends/vlm/prompt_library.h"

#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::subtask {
namespace {

const std::map<std::string, std::set<std::string>>& AllowedPlaceholders() {
  static const auto* const kMap = new std::map<std::string, std::set<std::string>>{
      {std::string(PromptLibrary::kGenerateSystem), {}},
      {std::string(PromptLibrary::kGenerateUser), {"instruction", "scene_text", "objects"}},
      {std::string(PromptLibrary::kPrecedenceSystem), {}},
      {std::string(PromptLibrary::kPrecedenceUser), {"scene_text", "objects", "subtasks"}},
      {std::string(PromptLibrary::kDescribeSystem), {}},
      {std::string(PromptLibrary::kDescribeUser), {"scene_text", "objects"}},
      {std::string(PromptLibrary::kRepairUser), {"error"}},
  };
  return *kMap;
}

std::vector<std::string> Placeholders(const std::string& text) {
  std::vector<std::string> names;
  for (size_t open = text.find("{{"); open != std::string::npos; open = text.find("{{", open + 2)) {
    const size_t close = text.find("}}", open + 2);
    if (close == std::string::npos) break;
    names.push_back(text.substr(open + 2, close - open - 2));
  }
  return names;
}

}  // namespace

absl::StatusOr<std::unique_ptr<PromptLibrary>> PromptLibrary::Load(const std::string& directory) {
  std::map<std::string, std::string> templates;
  for (const auto& [name, allowed] : AllowedPlaceholders()) {
    const std::string path = absl::StrCat(directory, "/", name, ".txt");
    std::ifstream file(path, std::ios::binary);
    if (!file) return absl::InvalidArgumentError(absl::StrCat("vlm.prompt_dir: cannot read ", path));
    std::ostringstream text;
    text << file.rdbuf();
    if (text.str().empty()) return absl::InvalidArgumentError(absl::StrCat("vlm.prompt_dir: ", path, " is empty"));
    for (const std::string& placeholder : Placeholders(text.str())) {
      if (allowed.count(placeholder) == 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            "vlm.prompt_dir: ", path, " uses {{", placeholder, "}}; allowed: ",
            allowed.empty() ? "none" : absl::StrJoin(allowed, ", ")));
      }
    }
    templates.emplace(name, text.str());
  }
  return std::unique_ptr<PromptLibrary>(new PromptLibrary(std::move(templates)));
}

std::string PromptLibrary::Render(absl::string_view name, const std::map<std::string, std::string>& values) const {
  const auto found = templates_.find(std::string(name));
  if (found == templates_.end()) return "";
  const std::string& text = found->second;
  std::string out;
  out.reserve(text.size());
  size_t position = 0;
  for (size_t open = text.find("{{"); open != std::string::npos; open = text.find("{{", position)) {
    const size_t close = text.find("}}", open + 2);
    if (close == std::string::npos) break;
    out.append(text, position, open - position);
    const auto value = values.find(text.substr(open + 2, close - open - 2));
    if (value != values.end()) out.append(value->second);
    position = close + 2;
  }
  out.append(text, position, std::string::npos);
  return out;
}

}  // namespace exs2d::subtask
