// The prompt templates of the vlm backend, read once from files in the repo (prompts/), with {{name}}
// placeholders filled per request. Every template and its allowed placeholders are checked at load, so a typo
// in a prompt file fails start-up rather than a request.
//
// Thread-safety: immutable after Load; Render may be called concurrently.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_PROMPT_LIBRARY_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_PROMPT_LIBRARY_H_

#include <map>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::subtask {

class PromptLibrary final {
 public:
  // Template names (files are <name>.txt in the folder).
  static constexpr absl::string_view kGenerateSystem = "generate_system";
  static constexpr absl::string_view kGenerateUser = "generate_user";
  static constexpr absl::string_view kPrecedenceSystem = "precedence_system";
  static constexpr absl::string_view kPrecedenceUser = "precedence_user";
  static constexpr absl::string_view kDescribeSystem = "describe_system";
  static constexpr absl::string_view kDescribeUser = "describe_user";
  static constexpr absl::string_view kRepairUser = "repair_user";

  // INVALID_ARGUMENT when a file is missing or unreadable, empty, or uses a placeholder not allowed for it.
  static absl::StatusOr<std::unique_ptr<PromptLibrary>> Load(const std::string& directory);

  // The template with each {{key}} replaced by values[key]; placeholders without a value become empty.
  std::string Render(absl::string_view name, const std::map<std::string, std::string>& values) const;

 private:
  explicit PromptLibrary(std::map<std::string, std::string> templates) : templates_(std::move(templates)) {}

  std::map<std::string, std::string> templates_;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_PROMPT_LIBRARY_H_
