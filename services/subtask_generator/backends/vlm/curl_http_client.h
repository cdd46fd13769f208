// A minimal HTTP POST client on libcurl, for the OpenAI-compatible model server. One curl easy handle per
// call, so calls from several threads never share state.
//
// Thread-safety: Post may be called concurrently (curl_global_init runs once in Create).
// Errors from Post: DEADLINE_EXCEEDED when the attempt's timeout fired, CANCELLED when `cancelled` said so
// during the exchange (libcurl's progress callback asks it at least once a second), UNAVAILABLE when the
// server could not be reached or the connection broke, INTERNAL for a libcurl setup failure. An HTTP error
// status is not an error here: it comes back in HttpResponse.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_CURL_HTTP_CLIENT_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_CURL_HTTP_CLIENT_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace exs2d::subtask {

struct HttpResponse {
  long status_code = 0;
  std::string body;
  std::optional<absl::Duration> retry_after;  // From a Retry-After header given in seconds.
};

class CurlHttpClient final {
 public:
  static absl::StatusOr<std::unique_ptr<CurlHttpClient>> Create();

  // POSTs `body` to `url`. `connect_timeout` bounds connecting, `total_timeout` the whole exchange; both are
  // rounded up to whole milliseconds and must be positive. `cancelled` (may be empty) aborts the exchange
  // when it returns true.
  absl::StatusOr<HttpResponse> Post(const std::string& url, const std::vector<std::string>& headers,
                                    const std::string& body, absl::Duration connect_timeout,
                                    absl::Duration total_timeout,
                                    const std::function<bool()>& cancelled = nullptr) const;

 private:
  CurlHttpClient() = default;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_CURL_HTTP_CLIENT_H_
