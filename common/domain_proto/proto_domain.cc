#include "common/domain_proto/proto_domain.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::domain {

absl::StatusOr<ObjectCategory> FromProto(common::v1::ObjectCategory category, absl::string_view field) {
  switch (category) {
    case common::v1::OBJECT_CATEGORY_UNSPECIFIED:
      return ObjectCategory::kUnknown;
    case common::v1::OBJECT_CATEGORY_BLOCK:
      return ObjectCategory::kBlock;
    case common::v1::OBJECT_CATEGORY_BOWL:
      return ObjectCategory::kBowl;
    case common::v1::OBJECT_CATEGORY_ZONE:
      return ObjectCategory::kZone;
    case common::v1::OBJECT_CATEGORY_LETTER:
      return ObjectCategory::kLetter;
    case common::v1::OBJECT_CATEGORY_KIT:
      return ObjectCategory::kKit;
    case common::v1::OBJECT_CATEGORY_KIT_HOLE:
      return ObjectCategory::kKitHole;
    case common::v1::OBJECT_CATEGORY_KIT_PIECE:
      return ObjectCategory::kKitPiece;
    default:
      return absl::InvalidArgumentError(absl::StrCat(field, ": unknown object category ", static_cast<int>(category)));
  }
}

common::v1::ObjectCategory ToProto(ObjectCategory category) {
  switch (category) {
    case ObjectCategory::kUnknown:
      return common::v1::OBJECT_CATEGORY_UNSPECIFIED;
    case ObjectCategory::kBlock:
      return common::v1::OBJECT_CATEGORY_BLOCK;
    case ObjectCategory::kBowl:
      return common::v1::OBJECT_CATEGORY_BOWL;
    case ObjectCategory::kZone:
      return common::v1::OBJECT_CATEGORY_ZONE;
    case ObjectCategory::kLetter:
      return common::v1::OBJECT_CATEGORY_LETTER;
    case ObjectCategory::kKit:
      return common::v1::OBJECT_CATEGORY_KIT;
    case ObjectCategory::kKitHole:
      return common::v1::OBJECT_CATEGORY_KIT_HOLE;
    case ObjectCategory::kKitPiece:
      return common::v1::OBJECT_CATEGORY_KIT_PIECE;
  }
  return common::v1::OBJECT_CATEGORY_UNSPECIFIED;
}

absl::StatusOr<SceneObject> FromProto(const common::v1::SceneObject& in, absl::string_view field) {
  SceneObject out;
  out.id = in.id();
  ASSIGN_OR_RETURN(out.category, FromProto(in.category(), absl::StrCat(field, ".category")));
  out.color = in.color();
  out.label = in.label();
  out.pose = {in.pose().x_m(), in.pose().y_m(), in.pose().yaw_rad()};
  out.top_height_m = in.top_height_m();
  out.size_x_m = in.size_m().x();
  out.size_y_m = in.size_m().y();
  out.size_z_m = in.size_m().z();
  const double values[] = {out.pose.x_m, out.pose.y_m, out.pose.yaw_rad, out.top_height_m,
                           out.size_x_m, out.size_y_m, out.size_z_m};
  for (double v : values) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError(absl::StrCat(field, ": non-finite pose or size"));
  }
  out.yaw_symmetry_rad = in.yaw_symmetry_rad();
  if (!(out.yaw_symmetry_rad >= 0.0 && out.yaw_symmetry_rad <= 2.0 * M_PI + 1e-9)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".yaw_symmetry_rad: expected [0, 2 pi], got ", out.yaw_symmetry_rad));
  }
  if (in.has_opening()) {
    out.opening = ContainerOpening{in.opening().wall_thickness_m(), in.opening().floor_height_m(),
                                   in.opening().corner_cut_m()};
    RETURN_IF_ERROR(ValidateOpening(out, field));
  }
  return out;
}

common::v1::SceneObject ToProto(const SceneObject& in) {
  common::v1::SceneObject out;
  out.set_id(in.id);
  out.set_category(ToProto(in.category));
  out.set_color(in.color);
  out.set_label(in.label);
  out.mutable_pose()->set_frame("world");
  out.mutable_pose()->set_x_m(in.pose.x_m);
  out.mutable_pose()->set_y_m(in.pose.y_m);
  out.mutable_pose()->set_yaw_rad(in.pose.yaw_rad);
  out.set_top_height_m(in.top_height_m);
  out.mutable_size_m()->set_x(in.size_x_m);
  out.mutable_size_m()->set_y(in.size_y_m);
  out.mutable_size_m()->set_z(in.size_z_m);
  out.set_yaw_symmetry_rad(in.yaw_symmetry_rad);
  if (in.opening.has_value()) {
    out.mutable_opening()->set_wall_thickness_m(in.opening->wall_thickness_m);
    out.mutable_opening()->set_floor_height_m(in.opening->floor_height_m);
    out.mutable_opening()->set_corner_cut_m(in.opening->corner_cut_m);
  }
  return out;
}

absl::StatusOr<SceneDescription> FromProto(const common::v1::SceneDescription& in, absl::string_view field) {
  SceneDescription out;
  out.text = in.text();
  for (int i = 0; i < in.objects_size(); ++i) {
    ASSIGN_OR_RETURN(SceneObject object, FromProto(in.objects(i), absl::StrCat(field, ".objects[", i, "]")));
    out.objects.push_back(std::move(object));
  }
  return out;
}

common::v1::SceneDescription ToProto(const SceneDescription& in) {
  common::v1::SceneDescription out;
  out.set_text(in.text);
  for (const SceneObject& object : in.objects) *out.add_objects() = ToProto(object);
  return out;
}

absl::StatusOr<ObjectRef> FromProto(const common::v1::ObjectRef& in, absl::string_view field) {
  ObjectRef out;
  out.object_id = in.object_id();
  ASSIGN_OR_RETURN(out.category, FromProto(in.category(), absl::StrCat(field, ".category")));
  out.color = in.color();
  out.label = in.label();
  out.description = in.description();
  return out;
}

common::v1::ObjectRef ToProto(const ObjectRef& in) {
  common::v1::ObjectRef out;
  out.set_object_id(in.object_id);
  out.set_category(ToProto(in.category));
  out.set_color(in.color);
  out.set_label(in.label);
  out.set_description(in.description);
  return out;
}

absl::StatusOr<Subtask> FromProto(const common::v1::Subtask& in, absl::string_view field) {
  Subtask out;
  out.id = in.id();
  out.text = in.text();
  ASSIGN_OR_RETURN(out.pick, FromProto(in.pick(), absl::StrCat(field, ".pick")));
  ASSIGN_OR_RETURN(out.target, FromProto(in.target(), absl::StrCat(field, ".target")));
  out.predecessors.assign(in.predecessors().begin(), in.predecessors().end());
  out.simultaneity_group = in.simultaneity_group();
  return out;
}

common::v1::Subtask ToProto(const Subtask& in) {
  common::v1::Subtask out;
  out.set_id(in.id);
  out.set_text(in.text);
  *out.mutable_pick() = ToProto(in.pick);
  *out.mutable_target() = ToProto(in.target);
  for (const std::string& p : in.predecessors) out.add_predecessors(p);
  out.set_simultaneity_group(in.simultaneity_group);
  return out;
}

absl::StatusOr<std::vector<Subtask>> FromProto(const common::v1::SubtaskDag& dag, absl::string_view field) {
  std::vector<Subtask> out;
  for (int i = 0; i < dag.subtasks_size(); ++i) {
    ASSIGN_OR_RETURN(Subtask subtask, FromProto(dag.subtasks(i), absl::StrCat(field, ".subtasks[", i, "]")));
    out.push_back(std::move(subtask));
  }
  return out;
}

common::v1::SubtaskDag ToProto(const std::vector<Subtask>& subtasks) {
  common::v1::SubtaskDag out;
  for (const Subtask& s : subtasks) *out.add_subtasks() = ToProto(s);
  return out;
}

}  // namespace exs2d::domain
