// libFuzzer target: any instruction text through the rules backend's parser (Parse and ParseAll). Checks: no
// crash; what parses has a non-empty summary.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "services/subtask_generator/backends/rules/instruction_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const exs2d::subtask::InstructionParser parser{exs2d::subtask::RulesBackendConfig{}};
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto parsed = parser.Parse(text);
  if (parsed.ok() && parsed->Summary().empty()) std::abort();
  parser.ParseAll(text).status().IgnoreError();
  return 0;
}
