#include "common/config/config_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace exs2d {
namespace {

std::string EnvToken(absl::string_view text) {
  std::string out(text);
  for (char& c : out) {
    c = absl::ascii_isalnum(static_cast<unsigned char>(c))
            ? absl::ascii_toupper(static_cast<unsigned char>(c))
            : '_';
  }
  return out;
}

std::string Describe(const YAML::Node& node) {
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a sequence";
  if (node.IsNull()) return "null";
  return absl::StrCat("'", node.Scalar(), "'");
}

// Collects the path of every leaf (scalar, null, empty map or empty sequence) of the document.
void CollectLeaves(const YAML::Node& node, const std::string& prefix, std::vector<std::string>* out) {
  if (node.IsMap() && node.size() > 0) {
    for (const auto& entry : node) {
      const std::string key = entry.first.Scalar();
      CollectLeaves(entry.second, prefix.empty() ? key : absl::StrCat(prefix, ".", key), out);
    }
  } else if (node.IsSequence() && node.size() > 0) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      CollectLeaves(node[i], prefix.empty() ? absl::StrCat(i) : absl::StrCat(prefix, ".", i), out);
    }
  } else if (!prefix.empty()) {
    out->push_back(prefix);
  }
}

std::string FormatDouble(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

EnvLookup ProcessEnvironment() {
  return [](const std::string& name) -> absl::optional<std::string> {
    const char* value = std::getenv(name.c_str());
    if (value == nullptr) return absl::nullopt;
    return std::string(value);
  };
}

ConfigReader::ConfigReader(YAML::Node root, std::string service_name, EnvLookup env, std::string source_name)
    : root_(std::move(root)),
      service_name_(std::move(service_name)),
      env_(std::move(env)),
      source_name_(std::move(source_name)) {}

absl::StatusOr<ConfigReader> ConfigReader::FromFile(const std::string& path, absl::string_view service_name,
                                                    EnvLookup env) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    return absl::InvalidArgumentError(
        absl::StrCat("config file '", path, "': cannot read: ", std::strerror(errno)));
  }
  std::stringstream contents;
  contents << file.rdbuf();
  return FromYamlString(contents.str(), service_name, std::move(env), path);
}

absl::StatusOr<ConfigReader> ConfigReader::FromYamlString(absl::string_view yaml,
                                                          absl::string_view service_name, EnvLookup env,
                                                          absl::string_view source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("config file '", source_name, "': YAML error at line ",
                                                   e.mark.line + 1, ", column ", e.mark.column + 1, ": ",
                                                   e.msg));
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "config file '", source_name, "': the top level must be a map of keys, got ", Describe(root)));
  }
  return ConfigReader(std::move(root), std::string(service_name), std::move(env), std::string(source_name));
}

ConfigReader ConfigReader::Empty(absl::string_view service_name, EnvLookup env) {
  return ConfigReader(YAML::Node(YAML::NodeType::Map), std::string(service_name), std::move(env), "<none>");
}

std::string ConfigReader::EnvVarName(absl::string_view key) const {
  return absl::StrCat("EXS2D_", EnvToken(service_name_), "_", EnvToken(key));
}

void ConfigReader::SetOverride(absl::string_view key, std::string value, std::string source) {
  overrides_[std::string(key)] = {std::move(value), std::move(source)};
}

YAML::Node ConfigReader::FindNode(absl::string_view key) const {
  // yaml-cpp's Node::operator= rewrites the node it refers to, so the walk rebinds with reset().
  YAML::Node current;
  current.reset(root_);
  for (absl::string_view segment : absl::StrSplit(key, '.')) {
    const std::string name(segment);
    if (current.IsMap()) {
      const YAML::Node& as_const = current;
      YAML::Node next = as_const[name];
      if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
      current.reset(next);
    } else if (current.IsSequence()) {
      std::size_t index = 0;
      if (!absl::SimpleAtoi(segment, &index) || index >= current.size()) {
        return YAML::Node(YAML::NodeType::Undefined);
      }
      const YAML::Node& as_const = current;
      YAML::Node next = as_const[index];
      current.reset(next);
    } else {
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return current;
}

absl::optional<ConfigReader::RawValue> ConfigReader::Lookup(absl::string_view key) const {
  if (auto it = overrides_.find(std::string(key)); it != overrides_.end()) {
    RawValue raw;
    raw.text = it->second.first;
    raw.source_note = absl::StrCat(" (from ", it->second.second, ")");
    return raw;
  }
  const std::string env_name = EnvVarName(key);
  if (absl::optional<std::string> value = env_(env_name); value.has_value()) {
    RawValue raw;
    raw.text = *value;
    raw.source_note = absl::StrCat(" (from environment variable ", env_name, ")");
    return raw;
  }
  YAML::Node node = FindNode(key);
  if (!node.IsDefined()) return absl::nullopt;
  RawValue raw;
  raw.from_file = true;
  raw.node = node;
  raw.is_scalar = node.IsScalar() || node.IsNull();
  raw.text = node.IsScalar() ? node.Scalar() : "";
  return raw;
}

bool ConfigReader::Has(absl::string_view key) const { return Lookup(key).has_value(); }

absl::Status ConfigReader::KeyError(absl::string_view key, absl::string_view reason) {
  return absl::InvalidArgumentError(absl::StrCat("config key '", key, "': ", reason));
}

absl::Status ConfigReader::ValueError(absl::string_view key, const RawValue& raw,
                                      absl::string_view expected) {
  const std::string got = raw.is_scalar ? absl::StrCat("'", raw.text, "'") : Describe(raw.node);
  return absl::InvalidArgumentError(
      absl::StrCat("config key '", key, "'", raw.source_note, ": expected ", expected, ", got ", got));
}

absl::Status ConfigReader::MissingError(absl::string_view key) const {
  return KeyError(key, absl::StrCat("required but missing (set it in the file or in ", EnvVarName(key), ")"));
}

absl::StatusOr<std::string> ConfigReader::GetString(absl::string_view key,
                                                    absl::optional<std::string> default_value) {
  used_keys_.insert(std::string(key));
  absl::optional<RawValue> raw = Lookup(key);
  if (!raw.has_value()) {
    if (default_value.has_value()) return *default_value;
    return MissingError(key);
  }
  if (!raw->is_scalar) return ValueError(key, *raw, "a string");
  return raw->text;
}

absl::StatusOr<int64_t> ConfigReader::GetInt(absl::string_view key, int64_t min, int64_t max,
                                             absl::optional<int64_t> default_value) {
  used_keys_.insert(std::string(key));
  const std::string expected = absl::StrCat("an integer in [", min, ", ", max, "]");
  absl::optional<RawValue> raw = Lookup(key);
  if (!raw.has_value()) {
    if (default_value.has_value()) return *default_value;
    return MissingError(key);
  }
  int64_t value = 0;
  if (!raw->is_scalar || !absl::SimpleAtoi(absl::StripAsciiWhitespace(raw->text), &value) || value < min ||
      value > max) {
    return ValueError(key, *raw, expected);
  }
  return value;
}

absl::StatusOr<double> ConfigReader::GetDouble(absl::string_view key, double min, double max,
                                               absl::optional<double> default_value) {
  used_keys_.insert(std::string(key));
  const std::string expected = absl::StrCat("a number in [", FormatDouble(min), ", ", FormatDouble(max), "]");
  absl::optional<RawValue> raw = Lookup(key);
  if (!raw.has_value()) {
    if (default_value.has_value()) return *default_value;
    return MissingError(key);
  }
  double value = 0;
  if (!raw->is_scalar || !absl::SimpleAtod(absl::StripAsciiWhitespace(raw->text), &value) ||
      !std::isfinite(value) || value < min || value > max) {
    return ValueError(key, *raw, expected);
  }
  return value;
}

absl::StatusOr<bool> ConfigReader::GetBool(absl::string_view key, absl::optional<bool> default_value) {
  used_keys_.insert(std::string(key));
  absl::optional<RawValue> raw = Lookup(key);
  if (!raw.has_value()) {
    if (default_value.has_value()) return *default_value;
    return MissingError(key);
  }
  if (raw->is_scalar) {
    const std::string lower = absl::AsciiStrToLower(absl::StripAsciiWhitespace(raw->text));
    if (lower == "true" || lower == "yes" || lower == "on" || lower == "1") return true;
    if (lower == "false" || lower == "no" || lower == "off" || lower == "0") return false;
  }
  return ValueError(key, *raw, "a boolean (true or false)");
}

absl::StatusOr<std::string> ConfigReader::GetEnum(absl::string_view key,
                                                  const std::vector<std::string>& allowed,
                                                  absl::optional<std::string> default_value) {
  used_keys_.insert(std::string(key));
  const std::string expected = absl::StrCat("one of [", absl::StrJoin(allowed, ", "), "]");
  absl::optional<RawValue> raw = Lookup(key);
  if (!raw.has_value()) {
    if (default_value.has_value()) return *default_value;
    return MissingError(key);
  }
  if (raw->is_scalar) {
    for (const std::string& candidate : allowed) {
      if (raw->text == candidate) return candidate;
    }
  }
  return ValueError(key, *raw, expected);
}

absl::StatusOr<std::vector<std::string>> ConfigReader::GetStringList(
    absl::string_view key, absl::optional<std::vector<std::string>> default_value) {
  used_keys_.insert(std::string(key));
  absl::optional<RawValue> raw = Lookup(key);
  if (!raw.has_value()) {
    if (default_value.has_value()) return *default_value;
    return MissingError(key);
  }
  std::vector<std::string> values;
  if (raw->from_file && raw->node.IsSequence()) {
    for (std::size_t i = 0; i < raw->node.size(); ++i) {
      const YAML::Node element = raw->node[i];
      if (!element.IsScalar()) {
        return KeyError(absl::StrCat(key, ".", i),
                        absl::StrCat("expected a string, got ", Describe(element)));
      }
      values.push_back(element.Scalar());
    }
    return values;
  }
  if (raw->from_file) {
    // A scalar in the file is not a list: YAML has its own list syntax there.
    if (!raw->node.IsNull()) return ValueError(key, *raw, "a sequence of strings");
    return values;
  }
  if (absl::StripAsciiWhitespace(raw->text).empty()) return values;
  for (absl::string_view part : absl::StrSplit(raw->text, ',')) {
    values.emplace_back(absl::StripAsciiWhitespace(part));
  }
  return values;
}

absl::StatusOr<int> ConfigReader::GetSequenceSize(absl::string_view key) {
  YAML::Node node = FindNode(key);
  if (!node.IsDefined() || node.IsNull() || (node.IsSequence() && node.size() == 0)) {
    used_keys_.insert(std::string(key));
    return 0;
  }
  // Elements are marked used one by one as their fields are read, so a stray field is still reported.
  if (!node.IsSequence()) {
    return KeyError(key, absl::StrCat("expected a sequence, got ", Describe(node)));
  }
  return static_cast<int>(node.size());
}

absl::Status ConfigReader::CheckAllKeysUsed() const {
  std::vector<std::string> leaves;
  CollectLeaves(root_, "", &leaves);
  for (const std::string& leaf : leaves) {
    bool used = false;
    // A leaf is used when it or one of its ancestors was read (a list read whole covers its elements).
    for (std::string prefix = leaf;;) {
      if (used_keys_.count(prefix) > 0) {
        used = true;
        break;
      }
      const std::size_t dot = prefix.rfind('.');
      if (dot == std::string::npos) break;
      prefix.resize(dot);
    }
    if (!used) return KeyError(leaf, absl::StrCat("unknown key in '", source_name_, "'"));
  }
  return absl::OkStatus();
}

}  // namespace exs2d
