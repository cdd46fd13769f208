#include "services/subtask_generator/backends/vlm/curl_http_client.h"

#include <curl/curl.h>

#include <cstdlib>
#include <mutex>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace exs2d::subtask {
namespace {

size_t AppendBody(char* data, size_t size, size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

size_t ReadHeader(char* data, size_t size, size_t count, void* user) {
  const absl::string_view line(data, size * count);
  auto* response = static_cast<HttpResponse*>(user);
  if (absl::StartsWithIgnoreCase(line, "retry-after:")) {
    const absl::string_view value = absl::StripAsciiWhitespace(line.substr(12));
    double seconds = 0.0;
    // The HTTP-date form is left out: a backoff of our own applies then.
    if (absl::SimpleAtod(value, &seconds) && seconds >= 0.0) response->retry_after = absl::Seconds(seconds);
  }
  return size * count;
}

// libcurl's progress callback: non-zero aborts the transfer (CURLE_ABORTED_BY_CALLBACK).
int AbortIfCancelled(void* user, curl_off_t /*dltotal*/, curl_off_t /*dlnow*/, curl_off_t /*ultotal*/,
                     curl_off_t /*ulnow*/) {
  const auto* cancelled = static_cast<const std::function<bool()>*>(user);
  return (*cancelled)() ? 1 : 0;
}

long ToMilliseconds(absl::Duration duration) {
  return std::max<long>(1, static_cast<long>(absl::ToInt64Milliseconds(absl::Ceil(duration, absl::Milliseconds(1)))));
}

struct CurlDeleter {
  void operator()(CURL* curl) const { curl_easy_cleanup(curl); }
};
struct HeaderListDeleter {
  void operator()(curl_slist* list) const { curl_slist_free_all(list); }
};

}  // namespace

absl::StatusOr<std::unique_ptr<CurlHttpClient>> CurlHttpClient::Create() {
  static std::once_flag once;
  static CURLcode init_result = CURLE_OK;
  std::call_once(once, [] { init_result = curl_global_init(CURL_GLOBAL_DEFAULT); });
  if (init_result != CURLE_OK) {
    return absl::InternalError(absl::StrCat("curl_global_init failed: ", curl_easy_strerror(init_result)));
  }
  return std::unique_ptr<CurlHttpClient>(new CurlHttpClient());
}

absl::StatusOr<HttpResponse> CurlHttpClient::Post(const std::string& url,
                                                  const std::vector<std::string>& headers,
                                                  const std::string& body, absl::Duration connect_timeout,
                                                  absl::Duration total_timeout,
                                                  const std::function<bool()>& cancelled) const {
  std::unique_ptr<CURL, CurlDeleter> curl(curl_easy_init());
  if (curl == nullptr) return absl::InternalError("curl_easy_init failed");
  curl_slist* raw_list = nullptr;
  for (const std::string& header : headers) raw_list = curl_slist_append(raw_list, header.c_str());
  // Without this curl waits for a "100 Continue" before sending bodies over 1 KiB.
  raw_list = curl_slist_append(raw_list, "Expect:");
  std::unique_ptr<curl_slist, HeaderListDeleter> header_list(raw_list);

  HttpResponse response;
  char error_buffer[CURL_ERROR_SIZE] = {0};
  CURL* handle = curl.get();
  curl_easy_setopt(handle, CURLOPT_URL, url.c_str());
  curl_easy_setopt(handle, CURLOPT_POST, 1L);
  curl_easy_setopt(handle, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(handle, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(handle, CURLOPT_HTTPHEADER, header_list.get());
  curl_easy_setopt(handle, CURLOPT_WRITEFUNCTION, &AppendBody);
  curl_easy_setopt(handle, CURLOPT_WRITEDATA, &response.body);
  curl_easy_setopt(handle, CURLOPT_HEADERFUNCTION, &ReadHeader);
  curl_easy_setopt(handle, CURLOPT_HEADERDATA, &response);
  curl_easy_setopt(handle, CURLOPT_CONNECTTIMEOUT_MS, ToMilliseconds(connect_timeout));
  curl_easy_setopt(handle, CURLOPT_TIMEOUT_MS, ToMilliseconds(total_timeout));
  // Signals cannot interrupt other threads' calls; timeouts then rely on curl's own clock.
  curl_easy_setopt(handle, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(handle, CURLOPT_ERRORBUFFER, error_buffer);
  curl_easy_setopt(handle, CURLOPT_ACCEPT_ENCODING, "");
  if (cancelled) {
    curl_easy_setopt(handle, CURLOPT_XFERINFOFUNCTION, &AbortIfCancelled);
    curl_easy_setopt(handle, CURLOPT_XFERINFODATA, &cancelled);
    curl_easy_setopt(handle, CURLOPT_NOPROGRESS, 0L);
  }

  const CURLcode code = curl_easy_perform(handle);
  if (code != CURLE_OK) {
    const std::string detail =
        absl::StrCat("POST ", url, ": ", error_buffer[0] != '\0' ? error_buffer : curl_easy_strerror(code));
    if (code == CURLE_OPERATION_TIMEDOUT) return absl::DeadlineExceededError(detail);
    if (code == CURLE_ABORTED_BY_CALLBACK) {
      return absl::CancelledError(
          absl::StrCat("POST ", url, ": the caller cancelled the call during the exchange"));
    }
    return absl::UnavailableError(detail);
  }
  curl_easy_getinfo(handle, CURLINFO_RESPONSE_CODE, &response.status_code);
  return response;
}

}  // namespace exs2d::subtask
