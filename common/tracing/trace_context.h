// W3C Trace Context (https://www.w3.org/TR/trace-context/) identifiers as the services pass them in gRPC
// metadata, key "traceparent":
//
//   traceparent: 00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01
//                ^^ version  ^^ trace-id (32 hex)    ^^ parent-id (16 hex) ^^ flags (01 = sampled)
//
// Parse rules (the spec's): lowercase hex only, trace-id and parent-id not all zeros, version "ff" invalid;
// a later version than 00 is read by its first four fields (more may follow after a '-'). A header that
// breaks them is INVALID_ARGUMENT naming `traceparent`, and the receiver then starts a new trace instead
// (the spec's rule: never propagate a malformed header).
//
// Thread-safety: pure functions; NewTrace/ChildSpan draw from a thread-local random generator.
#ifndef EXS2D_COMMON_TRACING_TRACE_CONTEXT_H_
#define EXS2D_COMMON_TRACING_TRACE_CONTEXT_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::tracing {

inline constexpr char kTraceparentKey[] = "traceparent";

struct TraceContext {
  std::string trace_id;  // 32 lowercase hex digits, the whole task's (or request's) id
  std::string span_id;   // 16 lowercase hex digits, the sender's span (the receiver's parent)
  uint8_t flags = 1;     // bit 0: sampled

  bool operator==(const TraceContext& other) const {
    return trace_id == other.trace_id && span_id == other.span_id && flags == other.flags;
  }
};

absl::StatusOr<TraceContext> ParseTraceparent(absl::string_view header);
// Version 00.
std::string FormatTraceparent(const TraceContext& context);

// A new trace (random trace-id and span-id, sampled).
TraceContext NewTrace();
// The same trace with a new span id: what a service sends on a call it makes while handling `parent`.
TraceContext ChildSpan(const TraceContext& parent);

}  // namespace exs2d::tracing

#endif  // EXS2D_COMMON_TRACING_TRACE_CONTEXT_H_
