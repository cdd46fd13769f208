// libFuzzer target: what an OpenAI-compatible VLM server may answer. The body goes through
// ParseChatCompletion and ErrorMessageOf; the text (the body itself too, as a model's content) through
// StripReasoning, ExtractJsonObject and ReadPlan / ReadPrecedence against a small scene. Checks: no crash, no
// exception escapes (nlohmann::json throws; the parsers must catch).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "services/subtask_generator/backends/vlm/model_reply.h"
#include "services/subtask_generator/backends/vlm/plan_json.h"

namespace {

exs2d::domain::SceneDescription Scene() {
  exs2d::domain::SceneDescription scene;
  for (const char* id : {"block_red_0", "bowl_red_0", "block_blue_0", "zone_0"}) {
    exs2d::domain::SceneObject object;
    object.id = id;
    object.category = std::string(id).rfind("bowl", 0) == 0    ? exs2d::domain::ObjectCategory::kBowl
                      : std::string(id).rfind("zone", 0) == 0 ? exs2d::domain::ObjectCategory::kZone
                                                               : exs2d::domain::ObjectCategory::kBlock;
    object.color = std::string(id).find("red") != std::string::npos ? "red" : "blue";
    scene.objects.push_back(object);
  }
  return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const exs2d::domain::SceneDescription scene = Scene();
  const std::string body(reinterpret_cast<const char*>(data), size);
  exs2d::subtask::ErrorMessageOf(body);
  absl::StatusOr<exs2d::subtask::ChatReply> reply = exs2d::subtask::ParseChatCompletion(body);
  for (const std::string& text : {reply.ok() ? reply->content : std::string(), body}) {
    const std::string stripped = exs2d::subtask::StripReasoning(text);
    absl::StatusOr<nlohmann::json> plan = exs2d::subtask::ExtractJsonObject(stripped, "subtasks");
    if (plan.ok()) {
      absl::StatusOr<std::vector<exs2d::domain::Subtask>> subtasks = exs2d::subtask::ReadPlan(*plan, scene);
      if (subtasks.ok()) exs2d::subtask::ReadPrecedence(*plan, *subtasks).IgnoreError();
    }
  }
  return 0;
}
