#include "common/logging/logging.h"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <string>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "common/logging/log_context.h"

namespace exs2d {
namespace {

// Writes "[k=v k2=v2] " when the calling thread has a log context, nothing otherwise.
class LogContextFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& /*msg*/, const std::tm& /*tm_time*/,
              spdlog::memory_buf_t& dest) override {
    const std::string context = CurrentLogContext();
    if (context.empty()) return;
    dest.push_back('[');
    dest.append(context.data(), context.data() + context.size());
    dest.push_back(']');
    dest.push_back(' ');
  }

  std::unique_ptr<spdlog::custom_flag_formatter> clone() const override {
    return std::make_unique<LogContextFlag>();
  }
};

}  // namespace

absl::StatusOr<spdlog::level::level_enum> ParseLogLevel(absl::string_view level) {
  const std::string lower = absl::AsciiStrToLower(level);
  if (lower == "trace") return spdlog::level::trace;
  if (lower == "debug") return spdlog::level::debug;
  if (lower == "info") return spdlog::level::info;
  if (lower == "warn" || lower == "warning") return spdlog::level::warn;
  if (lower == "error") return spdlog::level::err;
  if (lower == "critical") return spdlog::level::critical;
  if (lower == "off") return spdlog::level::off;
  return absl::InvalidArgumentError(absl::StrCat(
      "log level: expected one of trace, debug, info, warn, error, critical, off, got '", level, "'"));
}

absl::StatusOr<std::shared_ptr<spdlog::logger>> CreateLogger(absl::string_view service_name,
                                                             absl::string_view level,
                                                             std::vector<spdlog::sink_ptr> sinks) {
  if (service_name.empty()) return absl::InvalidArgumentError("log service name: must not be empty");
  absl::StatusOr<spdlog::level::level_enum> parsed = ParseLogLevel(level);
  if (!parsed.ok()) return parsed.status();
  auto logger = std::make_shared<spdlog::logger>(std::string(service_name), sinks.begin(), sinks.end());
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<LogContextFlag>('&').set_pattern(kLogPattern);
  logger->set_formatter(std::move(formatter));
  logger->set_level(*parsed);
  // Warnings and errors reach the container log at once even if the process dies right after.
  logger->flush_on(spdlog::level::warn);
  return logger;
}

absl::Status InitLogging(absl::string_view service_name, absl::string_view level) {
  absl::StatusOr<std::shared_ptr<spdlog::logger>> logger =
      CreateLogger(service_name, level, {std::make_shared<spdlog::sinks::stderr_sink_mt>()});
  if (!logger.ok()) return logger.status();
  spdlog::set_default_logger(*std::move(logger));
  return absl::OkStatus();
}

}  // namespace exs2d
