#include "common/validation/limit_table.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace exs2d::validation {
namespace {

using google::protobuf::FieldDescriptor;

bool IsFloating(const FieldDescriptor& field) {
  return field.cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE || field.cpp_type() == FieldDescriptor::CPPTYPE_FLOAT;
}

absl::Status CheckFits(const std::string& key, const FieldDescriptor& field, const FieldLimit& limit) {
  if (limit.max_bytes.has_value() && field.cpp_type() != FieldDescriptor::CPPTYPE_STRING) {
    return absl::InvalidArgumentError(absl::StrCat("limit '", key, "': max_bytes on a field that is not string/bytes"));
  }
  if (limit.max_count.has_value() && !field.is_repeated()) {
    return absl::InvalidArgumentError(absl::StrCat("limit '", key, "': max_count on a field that is not repeated"));
  }
  const bool has_range = !std::isinf(limit.min) || !std::isinf(limit.max) || limit.allow_non_finite;
  if (has_range && !IsFloating(field)) {
    return absl::InvalidArgumentError(absl::StrCat("limit '", key, "': a range on a field that is not float/double"));
  }
  if (std::isnan(limit.min) || std::isnan(limit.max) || limit.min > limit.max) {
    return absl::InvalidArgumentError(absl::StrCat("limit '", key, "': min must be <= max"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::shared_ptr<const LimitTable>> LimitTable::Create(DefaultLimits defaults, Entries entries,
                                                                     bool require_all_keys,
                                                                     const google::protobuf::DescriptorPool* pool) {
  if (pool == nullptr) pool = google::protobuf::DescriptorPool::generated_pool();
  std::shared_ptr<LimitTable> table(new LimitTable());
  table->defaults_ = defaults;
  for (const auto& [key, limit] : entries) {
    const FieldDescriptor* parent = nullptr;
    const FieldDescriptor* field = pool->FindFieldByName(key);
    if (field == nullptr) {
      // "<parent field>.<field>": the field of the parent's message type, only in that context.
      const size_t dot = key.rfind('.');
      if (dot != std::string::npos) {
        parent = pool->FindFieldByName(key.substr(0, dot));
        if (parent != nullptr && parent->message_type() != nullptr) {
          field = parent->message_type()->FindFieldByName(key.substr(dot + 1));
        }
      }
    }
    if (field == nullptr) {
      if (require_all_keys) {
        return absl::InvalidArgumentError(absl::StrCat("limit '", key, "': names no field"));
      }
      continue;
    }
    if (absl::Status fits = CheckFits(key, *field, limit); !fits.ok()) return fits;
    if (!table->by_field_.emplace(Key{parent, field}, limit).second) {
      return absl::InvalidArgumentError(absl::StrCat("limit '", key, "': listed twice"));
    }
  }
  table->entries_ = std::move(entries);
  return std::shared_ptr<const LimitTable>(std::move(table));
}

const FieldLimit* LimitTable::Find(const FieldDescriptor* field, const FieldDescriptor* parent) const {
  if (parent != nullptr) {
    auto in_context = by_field_.find(Key{parent, field});
    if (in_context != by_field_.end()) return &in_context->second;
  }
  auto plain = by_field_.find(Key{nullptr, field});
  return plain == by_field_.end() ? nullptr : &plain->second;
}

}  // namespace exs2d::validation
