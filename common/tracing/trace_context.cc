#include "common/tracing/trace_context.h"

#include <random>

#include "absl/strings/str_cat.h"

namespace exs2d::tracing {
namespace {

bool IsLowerHex(absl::string_view text) {
  for (const char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

bool AllZeros(absl::string_view text) { return text.find_first_not_of('0') == absl::string_view::npos; }

std::string RandomHex(int digits) {
  thread_local std::mt19937_64 generator{std::random_device{}()};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(digits);
  while (static_cast<int>(out.size()) < digits) {
    uint64_t bits = generator();
    for (int i = 0; i < 16 && static_cast<int>(out.size()) < digits; ++i, bits >>= 4) out.push_back(kHex[bits & 15]);
  }
  if (AllZeros(out)) out.back() = '1';  // all zeros is the spec's "invalid"
  return out;
}

absl::Status Invalid(absl::string_view why) {
  return absl::InvalidArgumentError(absl::StrCat("traceparent: ", why));
}

}  // namespace

absl::StatusOr<TraceContext> ParseTraceparent(absl::string_view header) {
  // version(2) - trace-id(32) - parent-id(16) - flags(2) = 55 characters.
  constexpr std::size_t kLength = 55;
  if (header.size() < kLength) return Invalid("expected 00-<32 hex>-<16 hex>-<2 hex>");
  const absl::string_view version = header.substr(0, 2);
  if (!IsLowerHex(version) || header[2] != '-' || header[35] != '-' || header[52] != '-') {
    return Invalid("expected 00-<32 hex>-<16 hex>-<2 hex>");
  }
  if (version == "ff") return Invalid("version ff is invalid");
  if (version == "00" && header.size() != kLength) return Invalid("version 00 has exactly 55 characters");
  if (version != "00" && header.size() > kLength && header[kLength] != '-') {
    return Invalid("fields after the flags must follow a '-'");
  }
  TraceContext context;
  context.trace_id = std::string(header.substr(3, 32));
  context.span_id = std::string(header.substr(36, 16));
  const absl::string_view flags = header.substr(53, 2);
  if (!IsLowerHex(context.trace_id) || !IsLowerHex(context.span_id) || !IsLowerHex(flags)) {
    return Invalid("ids and flags must be lowercase hex");
  }
  if (AllZeros(context.trace_id)) return Invalid("trace-id is all zeros");
  if (AllZeros(context.span_id)) return Invalid("parent-id is all zeros");
  context.flags = static_cast<uint8_t>(std::stoi(std::string(flags), nullptr, 16));
  return context;
}

std::string FormatTraceparent(const TraceContext& context) {
  static constexpr char kHex[] = "0123456789abcdef";
  const char flags[2] = {kHex[(context.flags >> 4) & 15], kHex[context.flags & 15]};
  return absl::StrCat("00-", context.trace_id, "-", context.span_id, "-", absl::string_view(flags, 2));
}

TraceContext NewTrace() {
  TraceContext context;
  context.trace_id = RandomHex(32);
  context.span_id = RandomHex(16);
  context.flags = 1;
  return context;
}

TraceContext ChildSpan(const TraceContext& parent) {
  TraceContext child = parent;
  child.span_id = RandomHex(16);
  return child;
}

}  // namespace exs2d::tracing
