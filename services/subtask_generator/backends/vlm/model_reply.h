// Reading what an OpenAI-compatible server sends back: the chat-completion envelope (including both error
// shapes, `{"error": {...}}` and the older flat `{"object": "error", "message": ..., "code": ...}`) and the
// JSON answer inside the model's text (bare, in a fenced block, or after reasoning such as Qwen3's
// <think>...</think>). Pure functions, thread-safe; no exception escapes.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_MODEL_REPLY_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_MODEL_REPLY_H_

#include <string>

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::subtask {

struct ChatReply {
  std::string content;        // choices[0].message.content (text parts joined).
  std::string reasoning;      // choices[0].message.reasoning_content, when the server splits it out.
  std::string finish_reason;  // "stop", "length", ...
};

// The message of an error body, in either shape, or empty when `body` is no error body.
std::string ErrorMessageOf(absl::string_view body);

// The reply in a 2xx body. UNAVAILABLE when the body is no chat completion (not JSON, no choices) or is an
// error body; its message quotes the server.
absl::StatusOr<ChatReply> ParseChatCompletion(absl::string_view body);

// `text` without reasoning: <think>...</think> blocks removed, and everything up to a lone closing </think>
// (templates that open the block in the prompt) dropped.
std::string StripReasoning(absl::string_view text);

// The JSON object the model meant as its answer: the whole text, else the last fenced ```json block that
// parses, else the last balanced {...} in the text that parses; among candidates one that has `required_key`
// wins. INVALID_ARGUMENT saying why when none is found (empty, not JSON, truncated).
absl::StatusOr<nlohmann::json> ExtractJsonObject(absl::string_view text, absl::string_view required_key);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_MODEL_REPLY_H_
