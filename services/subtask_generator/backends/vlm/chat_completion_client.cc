#include "services/subtask_generator/backends/vlm/chat_completion_client.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "common/status/status_macros.h"

namespace exs2d::subtask {
namespace {

absl::Duration Seconds(double seconds) { return absl::Milliseconds(std::llround(seconds * 1000.0)); }

}  // namespace

absl::StatusOr<std::unique_ptr<ChatCompletionClient>> ChatCompletionClient::Create(const VlmBackendConfig& config,
                                                                                   SleepFunction sleep) {
  if (config.base_url.empty()) return absl::InvalidArgumentError("vlm.base_url is empty");
  if (!absl::StartsWith(config.base_url, "http://") && !absl::StartsWith(config.base_url, "https://")) {
    return absl::InvalidArgumentError(absl::StrCat("vlm.base_url \"", config.base_url, "\" is not an http(s) URL"));
  }
  if (config.model.empty()) return absl::InvalidArgumentError("vlm.model is empty");
  if (!(config.connect_timeout_s > 0.0)) return absl::InvalidArgumentError("vlm.connect_timeout_s must be > 0");
  if (!(config.request_timeout_s > 0.0)) return absl::InvalidArgumentError("vlm.request_timeout_s must be > 0");
  if (config.max_attempts < 1) return absl::InvalidArgumentError("vlm.max_attempts must be >= 1");
  if (config.initial_backoff_s < 0.0 || config.max_backoff_s < 0.0 || config.max_retry_after_s < 0.0) {
    return absl::InvalidArgumentError("vlm backoff times must be >= 0");
  }
  if (!(config.backoff_multiplier >= 1.0)) return absl::InvalidArgumentError("vlm.backoff_multiplier must be >= 1");
  auto http = CurlHttpClient::Create();
  if (!http.ok()) return http.status();
  if (!sleep) sleep = [](absl::Duration duration) { absl::SleepFor(duration); };
  return std::unique_ptr<ChatCompletionClient>(new ChatCompletionClient(config, *std::move(http), std::move(sleep)));
}

ChatCompletionClient::ChatCompletionClient(const VlmBackendConfig& config, std::unique_ptr<CurlHttpClient> http,
                                           SleepFunction sleep)
    : config_(config), http_(std::move(http)), sleep_(std::move(sleep)) {
  url_ = absl::StrCat(absl::StripSuffix(config_.base_url, "/"), "/chat/completions");
  headers_ = {"Content-Type: application/json", "Accept: application/json"};
  if (!config_.api_key_env.empty()) {
    const char* key = std::getenv(config_.api_key_env.c_str());
    if (key != nullptr && key[0] != '\0') {
      headers_.push_back(absl::StrCat("Authorization: Bearer ", key));
    } else {
      spdlog::info("vlm: environment variable {} is not set; sending no Authorization header", config_.api_key_env);
    }
  }
}

absl::Status ChatCompletionClient::Wait(absl::Duration wait, const CallBounds& bounds) const {
  if (!bounds.cancelled) {
    sleep_(wait);
    return absl::OkStatus();
  }
  // In slices, so a caller who goes away during a backoff is noticed within one slice.
  while (wait > absl::ZeroDuration()) {
    if (bounds.IsCancelled())
      return absl::CancelledError("the caller cancelled the call during a retry backoff");
    const absl::Duration slice = std::min(wait, kCancelCheckInterval);
    sleep_(slice);
    wait -= slice;
  }
  return absl::OkStatus();
}

absl::StatusOr<ChatReply> ChatCompletionClient::Complete(const nlohmann::json& request,
                                                         const CallBounds& bounds) const {
  const absl::Time deadline = bounds.deadline;
  const std::string body = request.dump();
  absl::Duration backoff = Seconds(config_.initial_backoff_s);
  absl::Status last_failure = absl::UnavailableError("no attempt made");
  for (int attempt = 1; attempt <= config_.max_attempts; ++attempt) {
    if (absl::Status go_on = bounds.Check(absl::StrCat("model call attempt ", attempt)); !go_on.ok()) {
      if (attempt == 1 || absl::IsCancelled(go_on)) return go_on;
      return absl::Status(go_on.code(),
                          absl::StrCat(go_on.message(), "; last failure: ", last_failure.message()));
    }
    const absl::Duration left = deadline - absl::Now();
    const absl::Duration total_timeout = std::min(Seconds(config_.request_timeout_s), left);
    const absl::Duration connect_timeout = std::min(Seconds(config_.connect_timeout_s), total_timeout);
    absl::StatusOr<HttpResponse> response =
        http_->Post(url_, headers_, body, connect_timeout, total_timeout, bounds.cancelled);

    std::optional<absl::Duration> retry_after;
    if (!response.ok()) {
      if (absl::IsCancelled(response.status())) return response.status();
      if (response.status().code() == absl::StatusCode::kDeadlineExceeded && absl::Now() >= deadline) {
        return absl::DeadlineExceededError(absl::StrCat("deadline passed during the model call: ",
                                                        response.status().message()));
      }
      last_failure = response.status();
    } else if (response->status_code >= 200 && response->status_code < 300) {
      absl::StatusOr<ChatReply> reply = ParseChatCompletion(response->body);
      // A 2xx that is no completion is a server defect that retrying the same request will not cure.
      return reply;
    } else {
      const std::string message = ErrorMessageOf(response->body);
      const std::string detail = absl::StrCat("model server answered HTTP ", response->status_code,
                                              message.empty() ? "" : absl::StrCat(": ", message));
      if (response->status_code == 429 || response->status_code >= 500 || response->status_code == 408) {
        last_failure = absl::UnavailableError(detail);
        retry_after = response->retry_after;
      } else {
        return absl::FailedPreconditionError(detail);
      }
    }
    if (attempt == config_.max_attempts) break;
    absl::Duration wait = retry_after.has_value() ? std::min(*retry_after, Seconds(config_.max_retry_after_s))
                                                  : std::min(backoff, Seconds(config_.max_backoff_s));
    if (absl::Now() + wait >= deadline) {
      return absl::UnavailableError(absl::StrCat(last_failure.message(), "; not retrying: waiting ",
                                                 absl::FormatDuration(wait), " would pass the deadline"));
    }
    spdlog::warn("vlm: attempt {} of {} failed ({}); retrying in {}", attempt, config_.max_attempts,
                 std::string(last_failure.message()), absl::FormatDuration(wait));
    RETURN_IF_ERROR(Wait(wait, bounds));
    backoff = backoff * config_.backoff_multiplier;
  }
  return absl::UnavailableError(
      absl::StrCat("model server failed ", config_.max_attempts, " attempt(s); last: ", last_failure.message()));
}

}  // namespace exs2d::subtask
