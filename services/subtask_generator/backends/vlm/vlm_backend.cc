#include "services/subtask_generator/backends/vlm/vlm_backend.h"

#include <map>

#include <spdlog/spdlog.h>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/subtask_generator/backends/vlm/image_data_url.h"
#include "services/subtask_generator/backends/vlm/model_reply.h"
#include "services/subtask_generator/backends/vlm/plan_json.h"
#include "services/subtask_generator/plan_validator.h"

namespace exs2d::subtask {
namespace {

using nlohmann::json;

// Long enough for any plan the model should write; bounds what a runaway answer adds to the repair prompt.
constexpr size_t kMaxEchoedAnswer = 16000;

std::string Text(const std::string& text) { return text.empty() ? "(none)" : text; }

// A failure the fallback may answer: anything but a bad request.
// Not for a bad request (the fallback would refuse it too) nor for a caller who has gone away.
bool FallbackApplies(const absl::Status& status) {
  return status.code() != absl::StatusCode::kInvalidArgument && status.code() != absl::StatusCode::kCancelled;
}

absl::Status FallbackFailed(const absl::Status& fallback, const absl::Status& first) {
  return absl::Status(fallback.code(),
                      absl::StrCat(fallback.message(), " (rules fallback; the vlm backend failed first: ",
                                   first.message(), ")"));
}

}  // namespace

absl::StatusOr<std::unique_ptr<VlmBackend>> VlmBackend::Create(const VlmBackendConfig& config,
                                                              std::unique_ptr<SubtaskBackend> fallback,
                                                              ChatCompletionClient::SleepFunction sleep) {
  if (config.max_tokens < 1) return absl::InvalidArgumentError("vlm.max_tokens must be >= 1");
  if (config.repair_rounds < 0) return absl::InvalidArgumentError("vlm.repair_rounds must be >= 0");
  if (config.temperature < 0.0) return absl::InvalidArgumentError("vlm.temperature must be >= 0");
  if (config.jpeg_quality < 1 || config.jpeg_quality > 100) {
    return absl::InvalidArgumentError("vlm.jpeg_quality must be in [1, 100]");
  }
  ASSIGN_OR_RETURN(auto client, ChatCompletionClient::Create(config, std::move(sleep)));
  ASSIGN_OR_RETURN(auto prompts, PromptLibrary::Load(config.prompt_dir));
  return std::unique_ptr<VlmBackend>(
      new VlmBackend(config, std::move(client), std::move(prompts), std::move(fallback)));
}

VlmBackend::VlmBackend(const VlmBackendConfig& config, std::unique_ptr<ChatCompletionClient> client,
                       std::unique_ptr<PromptLibrary> prompts, std::unique_ptr<SubtaskBackend> fallback)
    : config_(config), client_(std::move(client)), prompts_(std::move(prompts)), fallback_(std::move(fallback)) {}

absl::StatusOr<json> VlmBackend::Messages(absl::string_view system_prompt, const std::string& user_prompt,
                                          const EncodedImage& image) const {
  json user = {{"role", "user"}};
  if (HasImage(image) && config_.send_image) {
    ASSIGN_OR_RETURN(std::string url, JpegDataUrl(image, config_.jpeg_quality));
    user["content"] = json::array({{{"type", "text"}, {"text", user_prompt}},
                                   {{"type", "image_url"}, {"image_url", {{"url", std::move(url)}}}}});
  } else {
    user["content"] = user_prompt;
  }
  return json::array({{{"role", "system"}, {"content", prompts_->Render(system_prompt, {})}}, std::move(user)});
}

json VlmBackend::Request(const json& messages, const json* response_format) const {
  json request = {{"model", config_.model},
                  {"messages", messages},
                  {"temperature", config_.temperature},
                  {"max_tokens", config_.max_tokens},
                  {"stream", false}};
  if (response_format != nullptr && config_.structured_output) request["response_format"] = *response_format;
  return request;
}

absl::Status VlmBackend::Converse(json messages, const json& response_format, absl::string_view required_key,
                                  const AcceptFunction& accept, const CallBounds& bounds,
                                  std::string* raw_text) const {
  std::string reason;
  for (int round = 0; round <= config_.repair_rounds; ++round) {
    ASSIGN_OR_RETURN(const ChatReply reply, client_->Complete(Request(messages, &response_format), bounds));
    // Some servers put the whole answer in the reasoning field when their reasoning parser misfires.
    const std::string& answer_text = reply.content.empty() ? reply.reasoning : reply.content;
    *raw_text = answer_text;
    if (reply.finish_reason == "length") {
      reason = "the answer was cut off at the token limit (finish_reason \"length\"); answer with the JSON object "
               "only, without reasoning";
    } else if (absl::StatusOr<json> answer = ExtractJsonObject(answer_text, required_key); !answer.ok()) {
      reason = std::string(answer.status().message());
    } else if (absl::Status accepted = accept(*answer); !accepted.ok()) {
      reason = std::string(accepted.message());
    } else {
      return absl::OkStatus();
    }
    spdlog::warn("vlm: unusable answer (round {} of {}): {}", round + 1, config_.repair_rounds + 1, reason);
    if (round == config_.repair_rounds) break;
    messages.push_back({{"role", "assistant"}, {"content", answer_text.substr(0, kMaxEchoedAnswer)}});
    messages.push_back({{"role", "user"}, {"content", prompts_->Render(PromptLibrary::kRepairUser, {{"error", reason}})}});
  }
  return absl::FailedPreconditionError(absl::StrCat("the model's answer is unusable after ", config_.repair_rounds,
                                                    " repair round(s): ", reason));
}

absl::StatusOr<SubtaskPlan> VlmBackend::GenerateSubtasks(const EncodedImage& image,
                                                         const domain::SceneDescription& scene,
                                                         absl::string_view instruction,
                                                         const CallBounds& bounds) {
  if (absl::StripAsciiWhitespace(instruction).empty()) return absl::InvalidArgumentError("instruction is empty");
  RETURN_IF_ERROR(ValidateScene(scene));
  ASSIGN_OR_RETURN(json messages,
                   Messages(PromptLibrary::kGenerateSystem,
                            prompts_->Render(PromptLibrary::kGenerateUser,
                                             {{"instruction", std::string(instruction)},
                                              {"scene_text", Text(scene.text)},
                                              {"objects", ObjectsForPrompt(scene)}}),
                            image));
  std::vector<domain::Subtask> subtasks;
  std::optional<PlanRefusal> refusal;
  const AcceptFunction accept = [&](const json& answer) -> absl::Status {
    ASSIGN_OR_RETURN(refusal, ReadRefusal(answer));
    if (refusal.has_value()) return absl::OkStatus();
    ASSIGN_OR_RETURN(std::vector<domain::Subtask> read, ReadPlan(answer, scene));
    RETURN_IF_ERROR(ValidatePlan(read, scene));
    subtasks = std::move(read);
    return absl::OkStatus();
  };
  std::string raw_text;
  const absl::Status status =
      Converse(std::move(messages), PlanResponseFormat(scene), "subtasks", accept, bounds, &raw_text);
  if (status.ok() && refusal.has_value()) {
    // The model's refusal is the instruction's fault, as the rules backend's: no repair, no fallback.
    return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction, "\" is not understood: the model "
                                                   "refused it over the word \"", refusal->word, "\"",
                                                   refusal->reason.empty() ? "" : absl::StrCat(": ", refusal->reason)));
  }
  if (status.ok()) {
    SubtaskPlan plan;
    plan.subtasks = std::move(subtasks);
    plan.backend = std::string(kName);
    plan.raw_model_text = std::move(raw_text);
    return plan;
  }
  if (fallback_ == nullptr || !FallbackApplies(status)) return status;
  spdlog::warn("vlm: falling back to {}: {}", std::string(fallback_->Name()), status.ToString());
  absl::StatusOr<SubtaskPlan> plan = fallback_->GenerateSubtasks(image, scene, instruction, bounds);
  if (!plan.ok()) return FallbackFailed(plan.status(), status);
  plan->fallback_reason = status.ToString();
  plan->raw_model_text = std::move(raw_text);
  return plan;
}

absl::StatusOr<SceneCaption> VlmBackend::DescribeScene(const EncodedImage& image,
                                                       const domain::SceneDescription& scene,
                                                       const CallBounds& bounds) {
  if (!HasImage(image) && scene.objects.empty() && scene.text.empty()) {
    return absl::InvalidArgumentError("DescribeScene needs an image or a scene description");
  }
  ASSIGN_OR_RETURN(json messages,
                   Messages(PromptLibrary::kDescribeSystem,
                            prompts_->Render(PromptLibrary::kDescribeUser,
                                             {{"scene_text", Text(scene.text)}, {"objects", ObjectsForPrompt(scene)}}),
                            image));
  absl::Status status;
  SceneCaption caption;
  absl::StatusOr<ChatReply> reply = client_->Complete(Request(messages, nullptr), bounds);
  if (!reply.ok()) {
    status = reply.status();
  } else {
    caption.raw_model_text = reply->content;
    caption.text = StripReasoning(reply->content);
    if (reply->finish_reason == "length") {
      status = absl::FailedPreconditionError("the caption was cut off at the token limit (finish_reason \"length\")");
    } else if (caption.text.empty()) {
      status = absl::FailedPreconditionError("the model returned an empty caption");
    }
  }
  if (status.ok()) {
    caption.backend = std::string(kName);
    return caption;
  }
  if (fallback_ == nullptr || !FallbackApplies(status)) return status;
  absl::StatusOr<SceneCaption> fallback = fallback_->DescribeScene(image, scene, bounds);
  if (!fallback.ok()) return FallbackFailed(fallback.status(), status);
  fallback->fallback_reason = status.ToString();
  fallback->raw_model_text = caption.raw_model_text;
  return fallback;
}

absl::StatusOr<SubtaskPlan> VlmBackend::InferPrecedence(const std::vector<domain::Subtask>& subtasks,
                                                        const EncodedImage& image,
                                                        const domain::SceneDescription& scene,
                                                        const CallBounds& bounds) {
  RETURN_IF_ERROR(ValidateScene(scene));
  std::vector<domain::Subtask> without_precedence = subtasks;
  for (domain::Subtask& subtask : without_precedence) subtask.predecessors.clear();
  if (absl::Status valid = ValidatePlan(without_precedence, scene); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("subtasks: ", valid.message()));
  }
  ASSIGN_OR_RETURN(json messages,
                   Messages(PromptLibrary::kPrecedenceSystem,
                            prompts_->Render(PromptLibrary::kPrecedenceUser,
                                             {{"subtasks", SubtasksForPrompt(without_precedence)},
                                              {"scene_text", Text(scene.text)},
                                              {"objects", ObjectsForPrompt(scene)}}),
                            image));
  std::vector<domain::Subtask> result;
  const AcceptFunction accept = [&](const json& answer) -> absl::Status {
    ASSIGN_OR_RETURN(std::vector<domain::Subtask> read, ReadPrecedence(answer, without_precedence));
    RETURN_IF_ERROR(domain::ValidateSubtaskDag(read));
    result = std::move(read);
    return absl::OkStatus();
  };
  std::string raw_text;
  const absl::Status status = Converse(std::move(messages), PrecedenceResponseFormat(without_precedence),
                                       "subtasks", accept, bounds, &raw_text);
  if (status.ok()) {
    SubtaskPlan plan;
    plan.subtasks = std::move(result);
    plan.backend = std::string(kName);
    plan.raw_model_text = std::move(raw_text);
    return plan;
  }
  if (fallback_ == nullptr || !FallbackApplies(status)) return status;
  absl::StatusOr<SubtaskPlan> plan = fallback_->InferPrecedence(subtasks, image, scene, bounds);
  if (!plan.ok()) return FallbackFailed(plan.status(), status);
  plan->fallback_reason = status.ToString();
  plan->raw_model_text = std::move(raw_text);
  return plan;
}

}  // namespace exs2d::subtask
