// Typed, validated reading of one service's YAML config, with every key overridable by an environment
// variable and, for a few keys, by a command-line flag. Each service fills its own plain struct from a
// ConfigReader at start-up; a bad value stops the service with the key and the reason.
//
// Keys are dotted paths into the YAML document; a numeric segment indexes a sequence:
//   server.port            -> file: {server: {port: 50051}}
//   arms.0.name            -> file: {arms: [{name: left}]}
// Precedence, lowest first: the getter's default, the file, the environment, overrides (flags).
//
// Environment mapping: EXS2D_<SERVICE>_<KEY>, where SERVICE is the service name and KEY the key path, both
// upper-cased with every character outside [A-Za-z0-9] turned into '_':
//   service "arm_gateway", key "server.port"           -> EXS2D_ARM_GATEWAY_SERVER_PORT
//   service "grounding",   key "backends.model.url"    -> EXS2D_GROUNDING_BACKENDS_MODEL_URL
//   service "coordinator", key "arms.1.name"           -> EXS2D_COORDINATOR_ARMS_1_NAME
// An environment value is the text of a scalar ("8080", "true", "0.25"); a string list is comma-separated.
// Environment variables can override keys that exist in the file and keys that exist only as defaults.
//
// Errors are INVALID_ARGUMENT with messages of the form
//   config key 'server.port': expected an integer in [0, 65535], got 'abc'
//   config key 'server.port' (from environment variable EXS2D_GROUNDING_SERVER_PORT): expected ...
//   config key 'backend': required but missing (set it in the file or in EXS2D_GROUNDING_BACKEND)
//   config key 'server.prot': unknown key                                  (CheckAllKeysUsed)
//   config file 'x.yaml': cannot read: No such file or directory
//   config file 'x.yaml': YAML error at line 3, column 7: ...
//
// Thread-safety: not thread-safe (getters record which keys were read); use it on one thread at start-up.
#ifndef EXS2D_COMMON_CONFIG_CONFIG_READER_H_
#define EXS2D_COMMON_CONFIG_CONFIG_READER_H_

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/optional.h"

namespace exs2d {

// Looks an environment variable up; nullopt when unset. Injected so tests do not touch the real environment.
using EnvLookup = std::function<absl::optional<std::string>(const std::string& name)>;

// getenv-backed lookup.
EnvLookup ProcessEnvironment();

class ConfigReader final {
 public:
  // Reads the YAML file at `path`. INVALID_ARGUMENT if it cannot be read, is not YAML, or its top level is
  // not a map (an empty file is an empty map). `service_name` selects the environment prefix.
  static absl::StatusOr<ConfigReader> FromFile(const std::string& path, absl::string_view service_name,
                                               EnvLookup env = ProcessEnvironment());
  // Same from YAML text; `source_name` names it in messages.
  static absl::StatusOr<ConfigReader> FromYamlString(absl::string_view yaml, absl::string_view service_name,
                                                     EnvLookup env = ProcessEnvironment(),
                                                     absl::string_view source_name = "<string>");
  // No file: only defaults, environment and overrides.
  static ConfigReader Empty(absl::string_view service_name, EnvLookup env = ProcessEnvironment());

  // The environment variable that overrides `key` (see the mapping above).
  std::string EnvVarName(absl::string_view key) const;

  // Highest precedence; `source` names it in messages, e.g. "--port".
  void SetOverride(absl::string_view key, std::string value, std::string source);

  // True if the key has a value from any source (file, environment, override).
  bool Has(absl::string_view key) const;

  // Each getter: `default_value` nullopt means the key is required. Values are range-checked inclusively.
  absl::StatusOr<std::string> GetString(absl::string_view key,
                                        absl::optional<std::string> default_value = absl::nullopt);
  absl::StatusOr<int64_t> GetInt(absl::string_view key, int64_t min, int64_t max,
                                 absl::optional<int64_t> default_value = absl::nullopt);
  absl::StatusOr<double> GetDouble(absl::string_view key, double min, double max,
                                   absl::optional<double> default_value = absl::nullopt);
  // true/false, yes/no, on/off, 1/0 (case-insensitive).
  absl::StatusOr<bool> GetBool(absl::string_view key, absl::optional<bool> default_value = absl::nullopt);
  // One of `allowed` (exact match).
  absl::StatusOr<std::string> GetEnum(absl::string_view key, const std::vector<std::string>& allowed,
                                      absl::optional<std::string> default_value = absl::nullopt);
  // A YAML sequence of scalars, or a comma-separated environment value.
  absl::StatusOr<std::vector<std::string>> GetStringList(
      absl::string_view key, absl::optional<std::vector<std::string>> default_value = absl::nullopt);

  // Number of elements of a sequence in the file (0 when absent); read the elements as "key.0.field", ...
  // INVALID_ARGUMENT if the key holds something other than a sequence.
  absl::StatusOr<int> GetSequenceSize(absl::string_view key);

  // The error a service reports for a value it validates itself (cross-field rules):
  // INVALID_ARGUMENT "config key '<key>': <reason>".
  static absl::Status KeyError(absl::string_view key, absl::string_view reason);

  // INVALID_ARGUMENT naming the first key present in the file that no getter read (a typo or a stale key).
  absl::Status CheckAllKeysUsed() const;

  const std::string& service_name() const { return service_name_; }

 private:
  // A value found for a key: scalar text plus where it came from.
  struct RawValue {
    bool is_scalar = true;
    bool from_file = false;
    std::string text;         // scalar text
    YAML::Node node;          // file node (sequences and maps); meaningful only when from_file
    std::string source_note;  // "" for the file, " (from environment variable X)" otherwise
  };

  ConfigReader(YAML::Node root, std::string service_name, EnvLookup env, std::string source_name);

  absl::optional<RawValue> Lookup(absl::string_view key) const;
  YAML::Node FindNode(absl::string_view key) const;
  static absl::Status ValueError(absl::string_view key, const RawValue& raw, absl::string_view expected);
  absl::Status MissingError(absl::string_view key) const;

  YAML::Node root_;
  std::string service_name_;
  EnvLookup env_;
  std::string source_name_;
  std::map<std::string, std::pair<std::string, std::string>> overrides_;  // key -> (value, source)
  std::set<std::string> used_keys_;
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_CONFIG_CONFIG_READER_H_
