// Service logging on spdlog: one logger per process, named after the service, installed as spdlog's default
// logger so any code can write `spdlog::info(...)`. Every line carries the service name and the calling
// thread's ScopedLogContext pairs (log_context.h):
//
//   [2025-01-01 12:00:00.123] [grounding] [info] [request_id=r7] grounded 'red block' at (0.41, -0.12) m
//
// With format "json" each line is one JSON object instead (for log collectors), the context pairs as fields:
//
//   {"time":"2025-01-01T12:00:00.123Z","service":"grounding","level":"info","trace_id":"4bf9...","msg":"..."}
//
// Lines are formatted on the calling thread (synchronous sinks only: an async logger would format on its
// worker thread and lose the context). Output goes to stderr, which is what containers collect.
//
//   int main(int argc, char** argv) {
//     ...
//     if (absl::Status s = InitLogging("grounding", config.server.log_level); !s.ok()) { ...exit 2... }
//
// Thread-safety: InitLogging/CreateLogger are meant for start-up (call before the service's threads start);
// the loggers themselves are thread-safe (spdlog *_mt sinks).
#ifndef EXS2D_COMMON_LOGGING_LOGGING_H_
#define EXS2D_COMMON_LOGGING_LOGGING_H_

#include <spdlog/spdlog.h>

#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d {

// Pattern used by every service logger; %& is the log-context flag (empty when no context is active).
inline constexpr char kLogPattern[] = "[%Y-%m-%d %H:%M:%S.%e] [%n] [%l] %&%v";

// "trace", "debug", "info", "warn" (or "warning"), "error", "critical", "off", case-insensitive.
// Anything else -> INVALID_ARGUMENT naming the accepted values.
absl::StatusOr<spdlog::level::level_enum> ParseLogLevel(absl::string_view level);

// A logger named `service_name` writing to `sinks` at `level`, as kLogPattern text or (`format` "json") JSON
// lines. Not registered anywhere. INVALID_ARGUMENT for an empty service name, a bad level or a format other
// than "text" and "json".
absl::StatusOr<std::shared_ptr<spdlog::logger>> CreateLogger(absl::string_view service_name,
                                                             absl::string_view level,
                                                             std::vector<spdlog::sink_ptr> sinks,
                                                             absl::string_view format = "text");

// CreateLogger with a stderr sink, installed as spdlog's default logger. Same status codes.
absl::Status InitLogging(absl::string_view service_name, absl::string_view level,
                         absl::string_view format = "text");

}  // namespace exs2d

#endif  // EXS2D_COMMON_LOGGING_LOGGING_H_
