// Backends chosen by name from config (CONVENTIONS: "implementations registered by name and chosen by
// config"), in one shape for every service. A service registers each backend's factory under its name once,
// reads the configured name through the registry and builds the backend from it:
//
//   const BackendRegistry<std::unique_ptr<Grounder>, GroundingConfig>& GroundingBackends();  // "classical",
//   ... ASSIGN_OR_RETURN(config.backend, GroundingBackends().ReadName(reader, "classical"));    // at
//   start-up ASSIGN_OR_RETURN(std::unique_ptr<Grounder> grounder, GroundingBackends().Create(config.backend,
//   config));
//
// An unknown name is refused the same way everywhere, naming the config key and listing the known names:
//   INVALID_ARGUMENT "config key 'backend': unknown grounding backend 'clasical' (known: classical, model,
//   ...)"
// Create returns that error too (for a name that did not come through ReadName), and otherwise what the
// backend's factory returns.
//
// Thread-safety: Register while setting up (one thread); afterwards the const methods are safe from any
// thread.
#ifndef EXS2D_COMMON_SERVICE_BACKEND_REGISTRY_H_
#define EXS2D_COMMON_SERVICE_BACKEND_REGISTRY_H_

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "common/config/config_reader.h"

namespace exs2d {

// Product: what a factory builds (a std::unique_ptr to the service's backend interface, or a bundle of them);
// Args: what every factory of this registry is given (the service's config, the cell).
template <typename Product, typename... Args>
class BackendRegistry {
 public:
  using Factory = std::function<absl::StatusOr<Product>(const Args&...)>;

  // `kind` names the backends in errors ("arm backend"); `config_key` is the key that selects one
  // ("backend").
  BackendRegistry(std::string kind, std::string config_key)
      : kind_(std::move(kind)), config_key_(std::move(config_key)) {}

  // Adds a backend. Registering a name twice is a programming error: the process aborts, saying which name.
  BackendRegistry& Register(std::string name, Factory factory) {
    if (Find(name) != nullptr) {
      std::fprintf(stderr, "%s registry: '%s' registered twice\n", kind_.c_str(), name.c_str());
      std::abort();
    }
    entries_.push_back({std::move(name), std::move(factory)});
    return *this;
  }

  // The registered names, in registration order.
  std::vector<std::string> names() const {
    std::vector<std::string> names;
    names.reserve(entries_.size());
    for (const Entry& entry : entries_) names.push_back(entry.name);
    return names;
  }

  // OK when `name` is registered; the unknown-name INVALID_ARGUMENT above otherwise.
  absl::Status CheckKnown(absl::string_view name) const {
    if (Find(name) != nullptr) return absl::OkStatus();
    return ConfigReader::KeyError(config_key_, absl::StrCat("unknown ", kind_, " '", name,
                                                            "' (known: ", absl::StrJoin(names(), ", "), ")"));
  }

  // The name under `config_key` (`default_name` when the key is absent), refused when it is not registered.
  absl::StatusOr<std::string> ReadName(ConfigReader& reader, const std::string& default_name) const {
    absl::StatusOr<std::string> name = reader.GetString(config_key_, default_name);
    if (!name.ok()) return name.status();
    if (absl::Status known = CheckKnown(*name); !known.ok()) return known;
    return name;
  }

  // Builds the backend registered as `name`.
  absl::StatusOr<Product> Create(absl::string_view name, const Args&... args) const {
    const Entry* entry = Find(name);
    if (entry == nullptr) return CheckKnown(name);
    return entry->factory(args...);
  }

 private:
  struct Entry {
    std::string name;
    Factory factory;
  };

  const Entry* Find(absl::string_view name) const {
    for (const Entry& entry : entries_) {
      if (entry.name == name) return &entry;
    }
    return nullptr;
  }

  std::string kind_;
  std::string config_key_;
  std::vector<Entry> entries_;
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVICE_BACKEND_REGISTRY_H_
