// common/domain plain types <-> exs2d.common.v1 messages (scene objects, subtasks, DAGs). Conversions from the
// wire validate what a plain type cannot represent (unknown enum values), naming the field; DAG structure is
// validated separately (domain::ValidateSubtaskDag), where callers decide what an invalid plan means.
//
// Thread-safety: free functions, no state.
#ifndef EXS2D_COMMON_DOMAIN_PROTO_PROTO_DOMAIN_H_
#define EXS2D_COMMON_DOMAIN_PROTO_PROTO_DOMAIN_H_

#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "exs2d/common/v1/scene.pb.h"
#include "exs2d/common/v1/subtask.pb.h"

namespace exs2d::domain {

absl::StatusOr<ObjectCategory> FromProto(common::v1::ObjectCategory category, absl::string_view field);
common::v1::ObjectCategory ToProto(ObjectCategory category);

absl::StatusOr<SceneObject> FromProto(const common::v1::SceneObject& object, absl::string_view field);
common::v1::SceneObject ToProto(const SceneObject& object);
absl::StatusOr<SceneDescription> FromProto(const common::v1::SceneDescription& scene, absl::string_view field);
common::v1::SceneDescription ToProto(const SceneDescription& scene);

absl::StatusOr<ObjectRef> FromProto(const common::v1::ObjectRef& ref, absl::string_view field);
common::v1::ObjectRef ToProto(const ObjectRef& ref);
absl::StatusOr<Subtask> FromProto(const common::v1::Subtask& subtask, absl::string_view field);
common::v1::Subtask ToProto(const Subtask& subtask);
absl::StatusOr<std::vector<Subtask>> FromProto(const common::v1::SubtaskDag& dag, absl::string_view field);
common::v1::SubtaskDag ToProto(const std::vector<Subtask>& subtasks);

}  // namespace exs2d::domain

#endif  // EXS2D_COMMON_DOMAIN_PROTO_PROTO_DOMAIN_H_
