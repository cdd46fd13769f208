#include "services/subtask_generator/backends/vlm/plan_json.h"

#include <cmath>
#include <map>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"
#include "services/subtask_generator/object_refs.h"

namespace exs2d::subtask {
namespace {

using nlohmann::json;

json StringEnum(const std::vector<std::string>& values) {
  json schema = {{"type", "string"}};
  if (!values.empty()) schema["enum"] = values;
  return schema;
}

json ResponseFormat(const std::string& name, json schema) {
  return {{"type", "json_schema"}, {"json_schema", {{"name", name}, {"strict", true}, {"schema", std::move(schema)}}}};
}

absl::StatusOr<std::vector<std::string>> ReadStringList(const json& item, const std::string& where) {
  std::vector<std::string> values;
  const auto field = item.find("predecessors");
  if (field == item.end() || field->is_null()) return values;
  if (!field->is_array()) return absl::InvalidArgumentError(absl::StrCat(where, ".predecessors is not an array"));
  for (size_t i = 0; i < field->size(); ++i) {
    if (!(*field)[i].is_string()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".predecessors[", i, "] is not a string"));
    }
    values.push_back((*field)[i].get<std::string>());
  }
  return values;
}

absl::StatusOr<std::string> ReadString(const json& item, const char* key, const std::string& where) {
  const auto field = item.find(key);
  if (field == item.end()) return absl::InvalidArgumentError(absl::StrCat(where, ".", key, " is missing"));
  if (!field->is_string()) return absl::InvalidArgumentError(absl::StrCat(where, ".", key, " is not a string"));
  return field->get<std::string>();
}

absl::StatusOr<const json*> ReadSubtaskArray(const json& answer) {
  if (!answer.is_object()) return absl::InvalidArgumentError("the answer is not a JSON object");
  const auto list = answer.find("subtasks");
  if (list == answer.end()) return absl::InvalidArgumentError("the answer has no \"subtasks\" field");
  if (!list->is_array()) return absl::InvalidArgumentError("\"subtasks\" is not an array");
  return &*list;
}

}  // namespace

nlohmann::json PlanResponseFormat(const domain::SceneDescription& scene) {
  std::vector<std::string> ids;
  for (const domain::SceneObject& object : scene.objects) ids.push_back(object.id);
  json item = {{"type", "object"},
               {"properties",
                {{"id", {{"type", "string"}}},
                 {"text", {{"type", "string"}}},
                 {"pick", StringEnum(ids)},
                 {"target", StringEnum(ids)},
                 {"predecessors", {{"type", "array"}, {"items", {{"type", "string"}}}}}}},
               {"required", {"id", "text", "pick", "target", "predecessors"}},
               {"additionalProperties", false}};
  // A refusal names the word the model could not follow (or what the scene lacks); null when it plans.
  json refusal = {{"type", "object"},
                  {"properties", {{"word", {{"type", "string"}}}, {"reason", {{"type", "string"}}}}},
                  {"required", {"word", "reason"}},
                  {"additionalProperties", false}};
  json schema = {{"type", "object"},
                 {"properties",
                  {{"subtasks", {{"type", "array"}, {"items", std::move(item)}}},
                   {"refusal", {{"anyOf", json::array({json{{"type", "null"}}, std::move(refusal)})}}}}},
                 {"required", {"subtasks", "refusal"}},
                 {"additionalProperties", false}};
  return ResponseFormat("subtask_plan", std::move(schema));
}

nlohmann::json PrecedenceResponseFormat(const std::vector<domain::Subtask>& subtasks) {
  std::vector<std::string> ids;
  for (const domain::Subtask& subtask : subtasks) ids.push_back(subtask.id);
  json item = {{"type", "object"},
               {"properties", {{"id", StringEnum(ids)}, {"predecessors", {{"type", "array"}, {"items", StringEnum(ids)}}}}},
               {"required", {"id", "predecessors"}},
               {"additionalProperties", false}};
  json schema = {{"type", "object"},
                 {"properties", {{"subtasks", {{"type", "array"}, {"items", std::move(item)}}}}},
                 {"required", {"subtasks"}},
                 {"additionalProperties", false}};
  return ResponseFormat("subtask_precedence", std::move(schema));
}

std::string ObjectsForPrompt(const domain::SceneDescription& scene) {
  std::vector<std::string> lines;
  for (const domain::SceneObject& object : scene.objects) {
    json line = {{"id", object.id},
                 {"category", std::string(domain::CategoryName(object.category))},
                 {"color", object.color},
                 {"label", NormalizeLabel(object.label)},
                 {"x_m", std::round(object.pose.x_m * 1000.0) / 1000.0},
                 {"y_m", std::round(object.pose.y_m * 1000.0) / 1000.0}};
    lines.push_back(line.dump());
  }
  return absl::StrJoin(lines, "\n");
}

std::string SubtasksForPrompt(const std::vector<domain::Subtask>& subtasks) {
  std::vector<std::string> lines;
  for (const domain::Subtask& subtask : subtasks) {
    json line = {{"id", subtask.id},
                 {"text", subtask.text},
                 {"pick", subtask.pick.object_id},
                 {"target", subtask.target.object_id}};
    lines.push_back(line.dump());
  }
  return absl::StrJoin(lines, "\n");
}

absl::StatusOr<std::vector<domain::Subtask>> ReadPlan(const nlohmann::json& answer,
                                                      const domain::SceneDescription& scene) {
  auto list = ReadSubtaskArray(answer);
  if (!list.ok()) return list.status();
  std::map<std::string, const domain::SceneObject*> objects;
  for (const domain::SceneObject& object : scene.objects) objects.emplace(object.id, &object);
  std::vector<domain::Subtask> subtasks;
  for (size_t i = 0; i < (*list)->size(); ++i) {
    const json& item = (**list)[i];
    const std::string where = absl::StrCat("subtasks[", i, "]");
    if (!item.is_object()) return absl::InvalidArgumentError(absl::StrCat(where, " is not an object"));
    domain::Subtask subtask;
    auto id = ReadString(item, "id", where);
    if (!id.ok()) return id.status();
    auto text = ReadString(item, "text", where);
    if (!text.ok()) return text.status();
    auto pick = ReadString(item, "pick", where);
    if (!pick.ok()) return pick.status();
    auto target = ReadString(item, "target", where);
    if (!target.ok()) return target.status();
    auto predecessors = ReadStringList(item, where);
    if (!predecessors.ok()) return predecessors.status();
    subtask.id = *std::move(id);
    subtask.text = *std::move(text);
    subtask.predecessors = *std::move(predecessors);
    // Unknown ids stay as given so that ValidatePlan can name them.
    if (auto found = objects.find(*pick); found != objects.end()) {
      subtask.pick = MakeObjectRef(*found->second);
    } else {
      subtask.pick.object_id = *pick;
    }
    if (auto found = objects.find(*target); found != objects.end()) {
      subtask.target = MakeObjectRef(*found->second);
    } else {
      subtask.target.object_id = *target;
    }
    subtasks.push_back(std::move(subtask));
  }
  return subtasks;
}

absl::StatusOr<std::optional<PlanRefusal>> ReadRefusal(const json& answer) {
  if (!answer.is_object()) return absl::InvalidArgumentError("the answer is not a JSON object");
  const auto refusal = answer.find("refusal");
  if (refusal == answer.end() || refusal->is_null()) return std::optional<PlanRefusal>();
  if (!refusal->is_object()) return absl::InvalidArgumentError("\"refusal\" is neither null nor an object");
  PlanRefusal out;
  ASSIGN_OR_RETURN(out.word, ReadString(*refusal, "word", "refusal"));
  if (absl::StripAsciiWhitespace(out.word).empty()) return absl::InvalidArgumentError("refusal.word is empty");
  if (refusal->contains("reason")) {
    ASSIGN_OR_RETURN(out.reason, ReadString(*refusal, "reason", "refusal"));
  }
  return std::optional<PlanRefusal>(std::move(out));
}

absl::StatusOr<std::vector<domain::Subtask>> ReadPrecedence(const nlohmann::json& answer,
                                                            std::vector<domain::Subtask> subtasks) {
  auto list = ReadSubtaskArray(answer);
  if (!list.ok()) return list.status();
  std::map<std::string, std::vector<std::string>> predecessors_of;
  std::set<std::string> known;
  for (const domain::Subtask& subtask : subtasks) known.insert(subtask.id);
  for (size_t i = 0; i < (*list)->size(); ++i) {
    const json& item = (**list)[i];
    const std::string where = absl::StrCat("subtasks[", i, "]");
    if (!item.is_object()) return absl::InvalidArgumentError(absl::StrCat(where, " is not an object"));
    auto id = ReadString(item, "id", where);
    if (!id.ok()) return id.status();
    if (known.count(*id) == 0) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".id \"", *id, "\" is not one of the given subtasks"));
    }
    auto predecessors = ReadStringList(item, where);
    if (!predecessors.ok()) return predecessors.status();
    if (!predecessors_of.emplace(*id, *std::move(predecessors)).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".id \"", *id, "\" appears twice"));
    }
  }
  std::vector<std::string> missing;
  for (domain::Subtask& subtask : subtasks) {
    const auto found = predecessors_of.find(subtask.id);
    if (found == predecessors_of.end()) {
      missing.push_back(subtask.id);
    } else {
      subtask.predecessors = found->second;
    }
  }
  if (!missing.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("the answer leaves out subtasks ", absl::StrJoin(missing, ", ")));
  }
  return subtasks;
}

}  // namespace exs2d::subtask
