#include "services/subtask_generator/backends/vlm/model_reply.h"

#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::subtask {
namespace {

using nlohmann::json;

json ParseOrDiscard(absl::string_view text) {
  return json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
}

std::string Clip(absl::string_view text, size_t limit = 300) {
  if (text.size() <= limit) return std::string(text);
  return absl::StrCat(text.substr(0, limit), "...");
}

std::string CodeText(const json& code) {
  if (code.is_string()) return code.get<std::string>();
  if (code.is_number_integer()) return std::to_string(code.get<long long>());
  return "";
}

// Offsets of the balanced {...} spans in `text`, respecting JSON strings.
std::vector<std::pair<size_t, size_t>> BalancedObjects(absl::string_view text) {
  std::vector<std::pair<size_t, size_t>> spans;
  for (size_t start = text.find('{'); start != absl::string_view::npos; start = text.find('{', start + 1)) {
    int depth = 0;
    bool in_string = false;
    for (size_t i = start; i < text.size(); ++i) {
      const char c = text[i];
      if (in_string) {
        if (c == '\\') {
          ++i;
        } else if (c == '"') {
          in_string = false;
        }
        continue;
      }
      if (c == '"') {
        in_string = true;
      } else if (c == '{') {
        ++depth;
      } else if (c == '}' && --depth == 0) {
        spans.emplace_back(start, i + 1);
        break;
      }
    }
  }
  return spans;
}

}  // namespace

std::string ErrorMessageOf(absl::string_view body) {
  const json parsed = ParseOrDiscard(body);
  if (!parsed.is_object()) return "";
  if (const auto error = parsed.find("error"); error != parsed.end()) {
    if (error->is_string()) return error->get<std::string>();
    if (error->is_object()) {
      std::string message;
      if (const auto m = error->find("message"); m != error->end() && m->is_string()) message = m->get<std::string>();
      std::string code;
      if (const auto c = error->find("code"); c != error->end()) code = CodeText(*c);
      if (code.empty()) {
        if (const auto t = error->find("type"); t != error->end() && t->is_string()) code = t->get<std::string>();
      }
      return code.empty() ? message : absl::StrCat(message, " (", code, ")");
    }
    return "error";
  }
  if (const auto object = parsed.find("object"); object != parsed.end() && *object == "error") {
    std::string message = "error";
    if (const auto m = parsed.find("message"); m != parsed.end() && m->is_string()) message = m->get<std::string>();
    std::string code;
    if (const auto c = parsed.find("code"); c != parsed.end()) code = CodeText(*c);
    return code.empty() ? message : absl::StrCat(message, " (", code, ")");
  }
  return "";
}

absl::StatusOr<ChatReply> ParseChatCompletion(absl::string_view body) {
  const json parsed = ParseOrDiscard(body);
  if (!parsed.is_object()) {
    return absl::UnavailableError(absl::StrCat("model server sent a body that is not JSON: ", Clip(body)));
  }
  if (std::string error = ErrorMessageOf(body); !error.empty()) {
    return absl::UnavailableError(absl::StrCat("model server error: ", error));
  }
  const auto choices = parsed.find("choices");
  if (choices == parsed.end() || !choices->is_array() || choices->empty() || !(*choices)[0].is_object()) {
    return absl::UnavailableError(absl::StrCat("model server reply has no choices: ", Clip(body)));
  }
  const json& choice = (*choices)[0];
  ChatReply reply;
  if (const auto finish = choice.find("finish_reason"); finish != choice.end() && finish->is_string()) {
    reply.finish_reason = finish->get<std::string>();
  }
  const auto message = choice.find("message");
  if (message == choice.end() || !message->is_object()) {
    return absl::UnavailableError(absl::StrCat("model server reply has no message: ", Clip(body)));
  }
  if (const auto content = message->find("content"); content != message->end()) {
    if (content->is_string()) {
      reply.content = content->get<std::string>();
    } else if (content->is_array()) {
      for (const json& part : *content) {
        if (part.is_object() && part.value("type", "") == "text" && part.contains("text") && part["text"].is_string()) {
          reply.content += part["text"].get<std::string>();
        }
      }
    }
  }
  for (const char* key : {"reasoning_content", "reasoning"}) {
    if (const auto reasoning = message->find(key); reasoning != message->end() && reasoning->is_string()) {
      reply.reasoning = reasoning->get<std::string>();
      break;
    }
  }
  return reply;
}

std::string StripReasoning(absl::string_view text) {
  std::string out(text);
  for (;;) {
    const size_t open = out.find("<think>");
    if (open == std::string::npos) break;
    const size_t close = out.find("</think>", open);
    if (close == std::string::npos) {
      out.erase(open);  // An unfinished thought holds no answer.
      break;
    }
    out.erase(open, close + 8 - open);
  }
  if (const size_t close = out.rfind("</think>"); close != std::string::npos) out.erase(0, close + 8);
  return std::string(absl::StripAsciiWhitespace(out));
}

absl::StatusOr<nlohmann::json> ExtractJsonObject(absl::string_view raw_text, absl::string_view required_key) {
  const std::string text = StripReasoning(raw_text);
  if (text.empty()) return absl::InvalidArgumentError("the reply holds no answer (empty after removing reasoning)");
  std::vector<json> candidates;
  if (json whole = ParseOrDiscard(text); whole.is_object()) candidates.push_back(std::move(whole));
  if (candidates.empty()) {
    // Fenced blocks: ```json ... ``` or ``` ... ```.
    for (size_t open = text.find("```"); open != std::string::npos;) {
      const size_t body_start = text.find('\n', open);
      if (body_start == std::string::npos) break;
      const size_t close = text.find("```", body_start);
      if (close == std::string::npos) break;
      if (json block = ParseOrDiscard(absl::string_view(text).substr(body_start + 1, close - body_start - 1));
          block.is_object()) {
        candidates.push_back(std::move(block));
      }
      open = text.find("```", close + 3);
    }
  }
  if (candidates.empty()) {
    for (const auto& [begin, end] : BalancedObjects(text)) {
      if (json object = ParseOrDiscard(absl::string_view(text).substr(begin, end - begin)); object.is_object()) {
        candidates.push_back(std::move(object));
      }
    }
  }
  if (candidates.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("the reply is not valid JSON and holds no JSON object: ", Clip(text)));
  }
  for (auto it = candidates.rbegin(); it != candidates.rend(); ++it) {
    if (it->contains(std::string(required_key))) return std::move(*it);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("the reply's JSON object has no \"", required_key, "\" field: ", Clip(candidates.back().dump())));
}

}  // namespace exs2d::subtask
