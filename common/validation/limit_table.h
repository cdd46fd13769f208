// The bounds a request must keep, field by field: one table per deployment (Exs2dRequestLimits() is the
// project's), read by RequestValidator. A field that is not listed gets the table's defaults, so every string,
// bytes and repeated field of every message is bounded, and every float and double must be finite unless its
// entry allows otherwise.
//
// Keys are protobuf full names of fields, "exs2d.common.v1.SceneDescription.objects"; a key may add one level
// of context, "<parent field full name>.<field name>" ("exs2d.common.v1.Box.size_m.x": Vector3.x only where
// a Box's size_m holds it), which wins over the plain field key. Keys are resolved against the generated
// descriptor pool once, at Create: lookups during validation are pointer lookups.
//
// Units: lengths of strings and bytes fields in bytes (UTF-8 bytes for strings), repeated counts in entries,
// numeric ranges in the field's own unit (the field name says it: _m, _s, _rad).
//
// Thread-safety: immutable after Create; safe to share between threads.
//
// Status codes: Create returns INVALID_ARGUMENT for a key that names no field (with `require_all_keys`), a
// malformed key, a range with min > max, or a bound set on a field whose type cannot carry it.
#ifndef EXS2D_COMMON_VALIDATION_LIMIT_TABLE_H_
#define EXS2D_COMMON_VALIDATION_LIMIT_TABLE_H_

#include <google/protobuf/descriptor.h>

#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace exs2d::validation {

// Bound of one field. Unset members fall back to the table's defaults.
struct FieldLimit {
  // string / bytes: most bytes (per element when repeated).
  std::optional<size_t> max_bytes;
  // repeated: most entries (checked before any entry is looked at).
  std::optional<size_t> max_count;
  // float / double (per element when repeated): inclusive range.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  // float / double: NaN and infinities accepted (the range is then checked for finite values only).
  bool allow_non_finite = false;
  // Why the bound is what it is (shown in docs/reliability.md's table); optional.
  std::string why;
};

// What applies to a field without an entry, and to the message as a whole.
struct DefaultLimits {
  size_t max_string_bytes = 1024;
  size_t max_bytes_bytes = 1024 * 1024;
  size_t max_repeated_count = 1024;
  // Unknown fields (sent by a newer client, or padding) up to this many bytes per message are stripped;
  // more are refused. Either way they are never passed on or stored.
  size_t max_unknown_field_bytes = 1024;
  // Message nesting depth (the request itself is depth 0).
  int max_depth = 32;
};

class LimitTable final {
 public:
  using Entries = std::vector<std::pair<std::string, FieldLimit>>;

  // Resolves `entries` against `pool` (the generated pool when null). With `require_all_keys` false, a key
  // whose message is not in the pool (a service binary links only the protos it serves) is skipped; with it
  // true, that is INVALID_ARGUMENT (the unit test links every proto and checks the project's table so).
  static absl::StatusOr<std::shared_ptr<const LimitTable>> Create(
      DefaultLimits defaults, Entries entries, bool require_all_keys = false,
      const google::protobuf::DescriptorPool* pool = nullptr);

  // The entry for `field` reached through `parent` (null at the request's top level), or null.
  const FieldLimit* Find(const google::protobuf::FieldDescriptor* field,
                         const google::protobuf::FieldDescriptor* parent) const;

  const DefaultLimits& defaults() const { return defaults_; }
  // The entries as given, for documentation.
  const Entries& entries() const { return entries_; }

 private:
  using Key = std::pair<const google::protobuf::FieldDescriptor*, const google::protobuf::FieldDescriptor*>;

  LimitTable() = default;

  DefaultLimits defaults_;
  Entries entries_;
  std::map<Key, FieldLimit> by_field_;  // (parent or null, field) -> limit
};

}  // namespace exs2d::validation

#endif  // EXS2D_COMMON_VALIDATION_LIMIT_TABLE_H_
