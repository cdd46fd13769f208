#include "common/logging/logging.h"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <chrono>
#include <ctime>
#include <string>
#include <string_view>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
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

void Append(spdlog::memory_buf_t& dest, std::string_view text) { dest.append(text.data(), text.data() + text.size()); }

// Appends `text` as a JSON string literal (quotes included).
void AppendJsonString(absl::string_view text, spdlog::memory_buf_t& dest) {
  static constexpr char kHex[] = "0123456789abcdef";
  dest.push_back('"');
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': Append(dest, std::string_view("\\\"")); break;
      case '\\': Append(dest, std::string_view("\\\\")); break;
      case '\n': Append(dest, std::string_view("\\n")); break;
      case '\r': Append(dest, std::string_view("\\r")); break;
      case '\t': Append(dest, std::string_view("\\t")); break;
      default:
        if (u < 0x20) {
          const char escaped[] = {'\\', 'u', '0', '0', kHex[u >> 4], kHex[u & 15]};
          dest.append(escaped, escaped + sizeof(escaped));
        } else {
          dest.push_back(c);  // UTF-8 passes through
        }
    }
  }
  dest.push_back('"');
}

// One JSON object per line: time (UTC, ms), service, level, the context pairs, msg.
class JsonFormatter final : public spdlog::formatter {
 public:
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    const auto since_epoch = msg.time.time_since_epoch();
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(since_epoch).count();
    const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
    std::tm utc{};
    gmtime_r(&seconds, &utc);
    char time_text[40];
    const std::size_t length = std::strftime(time_text, sizeof(time_text), "%Y-%m-%dT%H:%M:%S", &utc);
    const std::string time = absl::StrCat(absl::string_view(time_text, length), ".",
                                          absl::StrFormat("%03d", static_cast<int>(ms % 1000)), "Z");
    Append(dest, std::string_view("{\"time\":"));
    AppendJsonString(time, dest);
    Append(dest, std::string_view(",\"service\":"));
    AppendJsonString(absl::string_view(msg.logger_name.data(), msg.logger_name.size()), dest);
    Append(dest, std::string_view(",\"level\":"));
    const auto level = spdlog::level::to_string_view(msg.level);
    AppendJsonString(absl::string_view(level.data(), level.size()), dest);
    for (const auto& [key, value] : CurrentLogContextPairs()) {
      // "msg", "time", "service" and "level" stay ours; a context key that repeats one gets a "ctx_" prefix.
      const bool reserved = key == "msg" || key == "time" || key == "service" || key == "level";
      dest.push_back(',');
      AppendJsonString(reserved ? absl::StrCat("ctx_", key) : key, dest);
      dest.push_back(':');
      AppendJsonString(value, dest);
    }
    Append(dest, std::string_view(",\"msg\":"));
    AppendJsonString(absl::string_view(msg.payload.data(), msg.payload.size()), dest);
    Append(dest, std::string_view("}\n"));
  }

  std::unique_ptr<spdlog::formatter> clone() const override { return std::make_unique<JsonFormatter>(); }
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
                                                             std::vector<spdlog::sink_ptr> sinks,
                                                             absl::string_view format) {
  if (service_name.empty()) return absl::InvalidArgumentError("log service name: must not be empty");
  absl::StatusOr<spdlog::level::level_enum> parsed = ParseLogLevel(level);
  if (!parsed.ok()) return parsed.status();
  if (format != "text" && format != "json") {
    return absl::InvalidArgumentError(absl::StrCat("log format: expected text or json, got '", format, "'"));
  }
  auto logger = std::make_shared<spdlog::logger>(std::string(service_name), sinks.begin(), sinks.end());
  if (format == "json") {
    logger->set_formatter(std::make_unique<JsonFormatter>());
  } else {
    auto formatter = std::make_unique<spdlog::pattern_formatter>();
    formatter->add_flag<LogContextFlag>('&').set_pattern(kLogPattern);
    logger->set_formatter(std::move(formatter));
  }
  logger->set_level(*parsed);
  // Warnings and errors reach the container log at once even if the process dies right after.
  logger->flush_on(spdlog::level::warn);
  return logger;
}

absl::Status InitLogging(absl::string_view service_name, absl::string_view level, absl::string_view format) {
  absl::StatusOr<std::shared_ptr<spdlog::logger>> logger =
      CreateLogger(service_name, level, {std::make_shared<spdlog::sinks::stderr_sink_mt>()}, format);
  if (!logger.ok()) return logger.status();
  spdlog::set_default_logger(*std::move(logger));
  return absl::OkStatus();
}

}  // namespace exs2d
