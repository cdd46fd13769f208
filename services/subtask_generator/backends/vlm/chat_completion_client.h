// Calls POST {base_url}/chat/completions with retries: 429 (honouring Retry-After), 5xx, timeouts and
// connection failures are retried with exponential backoff (no jitter: deterministic, and one service talks
// to one model server); other 4xx never are. The caller's deadline bounds everything: each attempt's curl
// timeouts are min(configured, time left), and no backoff sleeps past it. A caller who goes away
// (CallBounds::cancelled) gets no further attempt: an exchange in flight is aborted, and a backoff is cut
// short.
//
// Thread-safety: Complete may be called concurrently.
// Errors from Complete: DEADLINE_EXCEEDED when the deadline passed first; CANCELLED when the caller went
// away; UNAVAILABLE when attempts ran out (the last failure quoted) or a backoff would cross the deadline;
// FAILED_PRECONDITION for a 4xx other than 429 (bad model name, bad key, request too large: our
// configuration, not the caller's request).
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_CHAT_COMPLETION_CLIENT_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_CHAT_COMPLETION_CLIENT_H_

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "services/subtask_generator/backends/vlm/curl_http_client.h"
#include "services/subtask_generator/backends/vlm/model_reply.h"
#include "services/subtask_generator/backends/vlm/vlm_backend_config.h"
#include "services/subtask_generator/call_bounds.h"

namespace exs2d::subtask {

class ChatCompletionClient final {
 public:
  // Waits for a backoff. Tests inject one that records instead of sleeping.
  using SleepFunction = std::function<void(absl::Duration)>;

  // INVALID_ARGUMENT for a config that cannot work (empty base_url or model, non-positive timeouts or
  // attempts, backoff multiplier below 1).
  static absl::StatusOr<std::unique_ptr<ChatCompletionClient>> Create(const VlmBackendConfig& config,
                                                                      SleepFunction sleep = nullptr);

  // Sends `request` (a chat-completion body) and returns the first choice.
  absl::StatusOr<ChatReply> Complete(const nlohmann::json& request, const CallBounds& bounds) const;

  // How often a backoff asks whether the caller has gone away.
  static constexpr absl::Duration kCancelCheckInterval = absl::Milliseconds(50);

  // The full URL requests go to.
  const std::string& url() const { return url_; }

 private:
  ChatCompletionClient(const VlmBackendConfig& config, std::unique_ptr<CurlHttpClient> http, SleepFunction sleep);
  // Sleeps `wait` (CANCELLED as soon as the caller goes away).
  absl::Status Wait(absl::Duration wait, const CallBounds& bounds) const;

  VlmBackendConfig config_;
  std::unique_ptr<CurlHttpClient> http_;
  SleepFunction sleep_;
  std::string url_;
  std::vector<std::string> headers_;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_CHAT_COMPLETION_CLIENT_H_
