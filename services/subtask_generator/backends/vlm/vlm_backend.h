// The "vlm" subtask backend: asks an OpenAI-compatible vision-language model (Qwen-VL style) for the plan,
// with the observation as a JPEG image part, prompts from template files (prompts/), temperature 0 and
// structured output (response_format json_schema, object ids as enums). The answer is untrusted: it is read
// leniently (bare JSON, fenced, after reasoning) but checked strictly (schema, ids, predecessors, cycles,
// scene objects); an unusable answer gets one repair round (config) that shows the model its answer and the
// reason. With a fallback backend (rules) configured, any failure but a bad request or a cancelled call is
// answered by the fallback and reported in fallback_reason.
//
// Thread-safety: immutable after Create; every method may be called concurrently (one HTTP exchange each).
// Errors (subtask_backend.h): INVALID_ARGUMENT for the request (empty instruction, bad scene, bad image);
// FAILED_PRECONDITION when the answer is still unusable after repair (truncated, not JSON, wrong schema,
// cycle, unknown object) or the server rejects the request with a 4xx other than 429; UNAVAILABLE when the
// server is unreachable or keeps failing; DEADLINE_EXCEEDED when the deadline passes first; CANCELLED when
// the caller goes away (no fallback then: nobody is waiting for its answer).
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_VLM_BACKEND_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_VLM_BACKEND_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "services/subtask_generator/backends/vlm/chat_completion_client.h"
#include "services/subtask_generator/backends/vlm/prompt_library.h"
#include "services/subtask_generator/backends/vlm/vlm_backend_config.h"
#include "services/subtask_generator/subtask_backend.h"

namespace exs2d::subtask {

class VlmBackend final : public SubtaskBackend {
 public:
  static constexpr absl::string_view kName = "vlm";

  // `fallback` (may be null) answers when the model fails. `sleep` replaces real sleeping between retries
  // (tests). INVALID_ARGUMENT for a bad config or unreadable prompt templates.
  static absl::StatusOr<std::unique_ptr<VlmBackend>> Create(const VlmBackendConfig& config,
                                                            std::unique_ptr<SubtaskBackend> fallback = nullptr,
                                                            ChatCompletionClient::SleepFunction sleep = nullptr);

  absl::string_view Name() const override { return kName; }

  absl::StatusOr<SubtaskPlan> GenerateSubtasks(const EncodedImage& image,
                                               const domain::SceneDescription& scene,
                                               absl::string_view instruction,
                                               const CallBounds& bounds) override;

  absl::StatusOr<SceneCaption> DescribeScene(const EncodedImage& image, const domain::SceneDescription& scene,
                                             const CallBounds& bounds) override;

  absl::StatusOr<SubtaskPlan> InferPrecedence(const std::vector<domain::Subtask>& subtasks,
                                              const EncodedImage& image,
                                              const domain::SceneDescription& scene,
                                              const CallBounds& bounds) override;

 private:
  using AcceptFunction = std::function<absl::Status(const nlohmann::json& answer)>;

  VlmBackend(const VlmBackendConfig& config, std::unique_ptr<ChatCompletionClient> client,
             std::unique_ptr<PromptLibrary> prompts, std::unique_ptr<SubtaskBackend> fallback);

  // System + user messages, the user's with the image part when there is an image to send.
  absl::StatusOr<nlohmann::json> Messages(absl::string_view system_prompt, const std::string& user_prompt,
                                          const EncodedImage& image) const;
  // Model calls until `accept` takes an answer or the repair rounds run out. `raw_text` gets the last reply.
  absl::Status Converse(nlohmann::json messages, const nlohmann::json& response_format,
                        absl::string_view required_key, const AcceptFunction& accept,
                        const CallBounds& bounds, std::string* raw_text) const;
  nlohmann::json Request(const nlohmann::json& messages, const nlohmann::json* response_format) const;

  VlmBackendConfig config_;
  std::unique_ptr<ChatCompletionClient> client_;
  std::unique_ptr<PromptLibrary> prompts_;
  std::unique_ptr<SubtaskBackend> fallback_;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_VLM_BACKEND_H_
