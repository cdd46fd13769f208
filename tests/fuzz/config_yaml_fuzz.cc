// libFuzzer target: a service config file's text through ConfigReader (yaml-cpp underneath) and the shared
// `server:` section reader, with no environment. Checks: no crash, no yaml-cpp exception escapes.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "common/config/config_reader.h"
#include "common/config/server_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<exs2d::ConfigReader> reader = exs2d::ConfigReader::FromYamlString(
      yaml, "fuzz", [](const std::string&) -> absl::optional<std::string> { return absl::nullopt; });
  if (!reader.ok()) return 0;
  exs2d::ReadServerConfig(*reader, 50000).status().IgnoreError();
  reader->GetStringList("arms").status().IgnoreError();
  reader->GetSequenceSize("arms").status().IgnoreError();
  reader->CheckAllKeysUsed().IgnoreError();
  return 0;
}
