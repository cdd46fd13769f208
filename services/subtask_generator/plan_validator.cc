#include "services/subtask_generator/plan_validator.h"

#include <map>
#include <set>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::subtask {

absl::Status ValidateScene(const domain::SceneDescription& scene) {
  if (scene.objects.empty()) {
    return absl::InvalidArgumentError("scene.objects is empty: subtasks name scene objects by id");
  }
  std::set<std::string> seen;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const std::string& id = scene.objects[i].id;
    if (id.empty()) return absl::InvalidArgumentError(absl::StrCat("scene.objects[", i, "].id is empty"));
    if (!seen.insert(id).second) {
      return absl::InvalidArgumentError(absl::StrCat("scene.objects[", i, "].id \"", id, "\" is a duplicate"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidatePlan(const std::vector<domain::Subtask>& subtasks, const domain::SceneDescription& scene) {
  if (subtasks.empty()) return absl::InvalidArgumentError("the plan has no subtasks");
  if (absl::Status dag = domain::ValidateSubtaskDag(subtasks); !dag.ok()) return dag;

  std::map<std::string, const domain::SceneObject*> objects;
  for (const domain::SceneObject& object : scene.objects) objects.emplace(object.id, &object);

  std::vector<std::string> problems;
  std::map<std::string, std::string> picked;  // object id -> the simultaneity group that picked it
  for (const domain::Subtask& subtask : subtasks) {
    const std::string where = absl::StrCat("subtask \"", subtask.id, "\"");
    if (subtask.text.empty()) problems.push_back(absl::StrCat(where, " has no text"));
    const auto pick = objects.find(subtask.pick.object_id);
    const auto target = objects.find(subtask.target.object_id);
    if (pick == objects.end()) {
      problems.push_back(absl::StrCat(where, " picks \"", subtask.pick.object_id, "\", which is not in the scene"));
    } else {
      const domain::ObjectCategory category = pick->second->category;
      if (category == domain::ObjectCategory::kZone || category == domain::ObjectCategory::kKit ||
          category == domain::ObjectCategory::kKitHole) {
        problems.push_back(absl::StrCat(where, " picks \"", subtask.pick.object_id, "\", a ",
                                        domain::CategoryName(category), ", which cannot be moved"));
      }
      // The members of one simultaneity group may grip one object together (a tray by both handles).
      const auto [first_pick, inserted] = picked.emplace(subtask.pick.object_id, subtask.simultaneity_group);
      if (!inserted &&
          (subtask.simultaneity_group.empty() || first_pick->second != subtask.simultaneity_group)) {
        problems.push_back(absl::StrCat(where, " picks \"", subtask.pick.object_id, "\" again"));
      }
    }
    if (target == objects.end()) {
      problems.push_back(
          absl::StrCat(where, " targets \"", subtask.target.object_id, "\", which is not in the scene"));
    }
    // A group's member may lay part of an object onto another part of it (fold-cloth: a cloth's near corner
    // onto its far corner, both arms at once).
    if (!subtask.pick.object_id.empty() && subtask.pick.object_id == subtask.target.object_id &&
        subtask.simultaneity_group.empty()) {
      problems.push_back(absl::StrCat(where, " places \"", subtask.pick.object_id, "\" on itself"));
    }
  }
  if (!problems.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("invalid plan: ", absl::StrJoin(problems, "; ")));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::subtask
