// The pieces of the Prometheus text exposition format (version 0.0.4) that the registry writes by hand:
// name checks, escaping and number formatting. Written here because Debian 12 packages no maintained
// Prometheus client library for C++ (prometheus-cpp is not in bookworm).
//
//   metric names  [a-zA-Z_:][a-zA-Z0-9_:]*
//   label names   [a-zA-Z_][a-zA-Z0-9_]*, not starting with "__" (reserved for Prometheus itself)
//   label values  any UTF-8; backslash, double quote and line feed are escaped as \\, \" and \n
//   HELP text     any UTF-8; backslash and line feed are escaped as \\ and \n
//   sample values shortest decimal that reads back to the same double; +Inf, -Inf, NaN
//
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_METRICS_TEXT_FORMAT_H_
#define EXS2D_COMMON_METRICS_TEXT_FORMAT_H_

#include <string>

#include "absl/strings/string_view.h"

namespace exs2d::metrics {

// The content type a scrape answer carries.
inline constexpr char kExpositionContentType[] = "text/plain; version=0.0.4; charset=utf-8";

bool IsValidMetricName(absl::string_view name);
bool IsValidLabelName(absl::string_view name);

std::string EscapeLabelValue(absl::string_view value);
std::string EscapeHelp(absl::string_view help);

// "3", "0.25", "1e-05", "+Inf", "-Inf", "NaN".
std::string FormatSampleValue(double value);

}  // namespace exs2d::metrics

#endif  // EXS2D_COMMON_METRICS_TEXT_FORMAT_H_
