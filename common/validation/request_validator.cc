#include "common/validation/request_validator.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/unknown_field_set.h>
#include <google/protobuf/wire_format.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"

namespace exs2d::validation {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// The path from the request to the field being checked, formatted only when something is wrong.
class FieldPath {
 public:
  void Push(const FieldDescriptor* field, int index) { segments_.push_back({field, index}); }
  void Pop() { segments_.pop_back(); }
  const FieldDescriptor* LastField() const { return segments_.empty() ? nullptr : segments_.back().field; }

  std::string Format(const FieldDescriptor* field = nullptr, int index = -1) const {
    std::string out;
    auto append = [&out](const FieldDescriptor* f, int i) {
      if (!out.empty()) out += '.';
      out += f->name();
      if (i >= 0) absl::StrAppend(&out, "[", i, "]");
    };
    for (const Segment& segment : segments_) append(segment.field, segment.index);
    if (field != nullptr) append(field, index);
    return out.empty() ? std::string("(request)") : out;
  }

 private:
  struct Segment {
    const FieldDescriptor* field;
    int index;  // -1 for a singular field
  };
  std::vector<Segment> segments_;
};

std::string Number(double value) { return absl::StrCat(value); }

class Walker {
 public:
  explicit Walker(const LimitTable& limits) : limits_(limits), defaults_(limits.defaults()) {}

  absl::Status Walk(const Message& message, int depth) {
    if (depth > defaults_.max_depth) {
      return absl::InvalidArgumentError(
          absl::StrCat(path_.Format(), ": nested deeper than ", defaults_.max_depth, " messages"));
    }
    const Reflection* reflection = message.GetReflection();
    std::vector<const FieldDescriptor*> fields;
    reflection->ListFields(message, &fields);
    const FieldDescriptor* parent = path_.LastField();

    // 1. Counts and lengths of this message's own fields, before any element is visited.
    for (const FieldDescriptor* field : fields) {
      const FieldLimit* limit = limits_.Find(field, parent);
      if (field->is_repeated()) {
        const size_t count = static_cast<size_t>(reflection->FieldSize(message, field));
        const size_t bound = limit != nullptr && limit->max_count ? *limit->max_count : defaults_.max_repeated_count;
        if (count > bound) {
          return absl::InvalidArgumentError(
              absl::StrCat(path_.Format(field), ": ", count, " entries, at most ", bound, " allowed"));
        }
      } else if (field->cpp_type() == FieldDescriptor::CPPTYPE_STRING) {
        std::string scratch;
        const std::string& value = reflection->GetStringReference(message, field, &scratch);
        RETURN_IF_ERROR(CheckBytes(field, limit, value.size(), -1));
      }
    }

    // 2. Unknown fields.
    const google::protobuf::UnknownFieldSet& unknown = reflection->GetUnknownFields(message);
    if (!unknown.empty()) {
      const size_t bytes = google::protobuf::internal::WireFormat::ComputeUnknownFieldsSize(unknown);
      if (bytes > defaults_.max_unknown_field_bytes) {
        std::vector<int> numbers;
        for (int i = 0; i < unknown.field_count() && numbers.size() < 8; ++i) {
          numbers.push_back(unknown.field(i).number());
        }
        return absl::InvalidArgumentError(absl::StrCat(path_.Format(), ": ", bytes,
                                                       " bytes of unknown fields (field numbers ",
                                                       absl::StrJoin(numbers, ", "), "), at most ",
                                                       defaults_.max_unknown_field_bytes, " allowed"));
      }
    }

    // 3 and 4. Elements and nested messages.
    for (const FieldDescriptor* field : fields) {
      const FieldLimit* limit = limits_.Find(field, parent);
      const int count = field->is_repeated() ? reflection->FieldSize(message, field) : 1;
      for (int i = 0; i < count; ++i) {
        const int index = field->is_repeated() ? i : -1;
        switch (field->cpp_type()) {
          case FieldDescriptor::CPPTYPE_DOUBLE:
            RETURN_IF_ERROR(CheckNumber(field, limit, index,
                                      field->is_repeated() ? reflection->GetRepeatedDouble(message, field, i)
                                                           : reflection->GetDouble(message, field)));
            break;
          case FieldDescriptor::CPPTYPE_FLOAT:
            RETURN_IF_ERROR(CheckNumber(field, limit, index,
                                      field->is_repeated() ? reflection->GetRepeatedFloat(message, field, i)
                                                           : reflection->GetFloat(message, field)));
            break;
          case FieldDescriptor::CPPTYPE_ENUM: {
            const int value = field->is_repeated() ? reflection->GetRepeatedEnumValue(message, field, i)
                                                   : reflection->GetEnumValue(message, field);
            if (field->enum_type()->FindValueByNumber(value) == nullptr) {
              return absl::InvalidArgumentError(
                  absl::StrCat(path_.Format(field, index), ": unknown ", field->enum_type()->name(), " value ",
                               value));
            }
            break;
          }
          case FieldDescriptor::CPPTYPE_STRING:
            if (field->is_repeated()) {
              std::string scratch;
              const std::string& value = reflection->GetRepeatedStringReference(message, field, i, &scratch);
              RETURN_IF_ERROR(CheckBytes(field, limit, value.size(), index));
            }
            break;
          case FieldDescriptor::CPPTYPE_MESSAGE: {
            const Message& child = field->is_repeated() ? reflection->GetRepeatedMessage(message, field, i)
                                                        : reflection->GetMessage(message, field);
            path_.Push(field, index);
            absl::Status status = Walk(child, depth + 1);
            path_.Pop();
            if (!status.ok()) return status;
            break;
          }
          default:
            break;  // Integers and bools: any value fits the wire type; handlers check meaning.
        }
      }
    }
    return absl::OkStatus();
  }

 private:
  absl::Status CheckBytes(const FieldDescriptor* field, const FieldLimit* limit, size_t size, int index) const {
    const bool is_bytes = field->type() == FieldDescriptor::TYPE_BYTES;
    const size_t bound = limit != nullptr && limit->max_bytes
                             ? *limit->max_bytes
                             : (is_bytes ? defaults_.max_bytes_bytes : defaults_.max_string_bytes);
    if (size > bound) {
      return absl::InvalidArgumentError(
          absl::StrCat(path_.Format(field, index), ": ", size, " bytes, at most ", bound, " allowed"));
    }
    return absl::OkStatus();
  }

  absl::Status CheckNumber(const FieldDescriptor* field, const FieldLimit* limit, int index, double value) const {
    const bool allow_non_finite = limit != nullptr && limit->allow_non_finite;
    if (!std::isfinite(value)) {
      if (allow_non_finite) return absl::OkStatus();
      return absl::InvalidArgumentError(absl::StrCat(path_.Format(field, index), ": not finite (",
                                                     std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf"),
                                                     ")"));
    }
    if (limit != nullptr && (value < limit->min || value > limit->max)) {
      return absl::InvalidArgumentError(absl::StrCat(path_.Format(field, index), ": ", Number(value),
                                                     " is outside [", Number(limit->min), ", ",
                                                     Number(limit->max), "]"));
    }
    return absl::OkStatus();
  }

  const LimitTable& limits_;
  const DefaultLimits& defaults_;
  FieldPath path_;
};

}  // namespace

RequestValidator::RequestValidator(std::shared_ptr<const LimitTable> limits) : limits_(std::move(limits)) {}

absl::Status RequestValidator::Check(const Message& message) const {
  Walker walker(*limits_);
  return walker.Walk(message, 0);
}

absl::Status RequestValidator::Validate(Message& message) const {
  absl::Status status = Check(message);
  if (status.ok()) message.DiscardUnknownFields();
  return status;
}

}  // namespace exs2d::validation
