#include "tools/scaleout/rpc_counts.h"

#include <httplib.h>

#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace exs2d::scaleout {
namespace {

constexpr absl::string_view kHandledTotal = "exs2d_rpc_server_handled_total{";

// The value of label `name` in `labels` (`a="x",b="y"`), or "" when absent. Our label values hold no quote.
std::string Label(absl::string_view labels, absl::string_view name) {
  const std::string key = absl::StrCat(name, "=\"");
  for (size_t at = labels.find(key); at != absl::string_view::npos; at = labels.find(key, at + 1)) {
    if (at != 0 && labels[at - 1] != ',') continue;
    const size_t begin = at + key.size();
    const size_t end = labels.find('"', begin);
    if (end == absl::string_view::npos) return "";
    return std::string(labels.substr(begin, end - begin));
  }
  return "";
}

}  // namespace

absl::StatusOr<RpcCounts> ParseRpcCounts(absl::string_view exposition) {
  RpcCounts counts;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(exposition, '\n')) {
    ++line_number;
    if (!absl::ConsumePrefix(&line, kHandledTotal)) continue;
    const size_t close = line.rfind('}');
    double value = 0.0;
    const std::string method =
        close == absl::string_view::npos ? "" : Label(line.substr(0, close), "grpc_method");
    const std::string code =
        close == absl::string_view::npos ? "" : Label(line.substr(0, close), "grpc_code");
    if (method.empty() || code.empty() ||
        !absl::SimpleAtod(absl::StripAsciiWhitespace(line.substr(close + 1)), &value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("metrics line ", line_number,
                       ": not a handled_total sample with grpc_method, grpc_code and a "
                       "value: '",
                       line.substr(0, 160), "'"));
    }
    counts[{method, code}] += value;
  }
  return counts;
}

absl::StatusOr<RpcCounts> ScrapeRpcCounts(const std::string& address, absl::Duration timeout) {
  const size_t colon = address.rfind(':');
  int port = 0;
  if (colon == std::string::npos || colon == 0 || !absl::SimpleAtoi(address.substr(colon + 1), &port) ||
      port <= 0 || port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("metrics address: '", address, "' is not host:port"));
  }
  httplib::Client client(address.substr(0, colon), port);
  const int64_t micros = absl::ToInt64Microseconds(timeout);
  client.set_connection_timeout(micros / 1000000, micros % 1000000);
  client.set_read_timeout(micros / 1000000, micros % 1000000);
  httplib::Result response = client.Get("/metrics");
  if (!response) {
    return absl::UnavailableError(
        absl::StrCat("GET http://", address, "/metrics: ", httplib::to_string(response.error())));
  }
  if (response->status != 200) {
    return absl::UnavailableError(absl::StrCat("GET http://", address, "/metrics: HTTP ", response->status));
  }
  absl::StatusOr<RpcCounts> counts = ParseRpcCounts(response->body);
  if (!counts.ok())
    return absl::InvalidArgumentError(
        absl::StrCat("http://", address, "/metrics: ", counts.status().message()));
  return counts;
}

double CountDelta(const RpcCounts& before, const RpcCounts& after, const std::string& method,
                  const std::string& code) {
  double delta = 0.0;
  for (const auto& [key, value] : after) {
    if (key.first != method || (!code.empty() && key.second != code)) continue;
    auto it = before.find(key);
    delta += value - (it == before.end() ? 0.0 : it->second);
  }
  return delta;
}

}  // namespace exs2d::scaleout
