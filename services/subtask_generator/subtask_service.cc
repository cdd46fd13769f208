#include "services/subtask_generator/subtask_service.h"

#include "absl/strings/str_cat.h"
#include "common/client/call_context.h"
#include "common/domain_proto/proto_domain.h"
#include "common/grpc_status/grpc_status.h"
#include "common/metrics/metric_registry.h"
#include "common/metrics/scoped_timer.h"
#include "common/observation/proto_observation.h"
#include "common/status/status_macros.h"

namespace exs2d::subtask {
namespace {

constexpr size_t kMaxInstructionBytes = 4096;

// Time in the backend (the model call for `vlm`), per operation.
metrics::Histogram& BackendSeconds(absl::string_view backend, absl::string_view operation) {
  static metrics::MetricFamily<metrics::Histogram>& family = metrics::MetricRegistry::Default().AddHistogram(
      "exs2d_subtask_backend_seconds", "Time in the subtask backend (the model call for vlm), seconds.",
      {"backend", "operation"}, metrics::LatencyBucketsSeconds());
  return family.WithLabels({std::string(backend), std::string(operation)});
}

// A plan that came from another backend than the configured one (the VLM's answer was unusable).
void CountFallback(absl::string_view configured, const std::string& used, const std::string& reason) {
  static metrics::MetricFamily<metrics::Counter>& family = metrics::MetricRegistry::Default().AddCounter(
      "exs2d_subtask_fallbacks_total", "Plans answered by a fallback backend, by configured and used backend.",
      {"configured", "used"});
  if (!reason.empty()) family.WithLabels({std::string(configured), used}).Increment();
}

// The call's deadline, and whether its caller has gone away (asked between and during model calls).
CallBounds BoundsOf(grpc::ServerContext& context) {
  return CallBounds(CallDeadline(context), [&context] { return context.IsCancelled(); });
}

// The color image of an observation as the backend takes it (encoded, as it came); none when absent.
absl::StatusOr<EncodedImage> ImageOf(const common::v1::Observation& observation, bool present) {
  EncodedImage image;
  if (!present || !observation.has_color()) return image;
  ASSIGN_OR_RETURN(image.encoding, observation::FromProto(observation.color().encoding(), "observation.color"));
  image.width = static_cast<int>(observation.color().width());
  image.height = static_cast<int>(observation.color().height());
  image.data = observation.color().data();
  return image;
}

void ToProto(const SubtaskPlan& plan, common::v1::SubtaskDag* dag) { *dag = domain::ToProto(plan.subtasks); }

}  // namespace

grpc::Status SubtaskServiceImpl::GenerateSubtasks(grpc::ServerContext* context,
                                                  const v1::GenerateSubtasksRequest* request,
                                                  v1::GenerateSubtasksResponse* response) {
  if (request->instruction().empty()) {
    return ToGrpcStatus(absl::InvalidArgumentError("instruction: required"));
  }
  if (request->instruction().size() > kMaxInstructionBytes) {
    return ToGrpcStatus(absl::InvalidArgumentError(absl::StrCat("instruction: at most ", kMaxInstructionBytes, " bytes")));
  }
  absl::StatusOr<domain::SceneDescription> scene = domain::FromProto(request->scene(), "scene");
  if (!scene.ok()) return ToGrpcStatus(scene.status());
  absl::StatusOr<EncodedImage> image = ImageOf(request->observation(), request->has_observation());
  if (!image.ok()) return ToGrpcStatus(image.status());
  absl::StatusOr<SubtaskPlan> plan = [&] {
    metrics::ScopedTimer timer(BackendSeconds(backend_->Name(), "GenerateSubtasks"));
    return backend_->GenerateSubtasks(*image, *scene, request->instruction(), BoundsOf(*context));
  }();
  if (!plan.ok()) return ToGrpcStatus(plan.status());
  CountFallback(backend_->Name(), plan->backend, plan->fallback_reason);
  ToProto(*plan, response->mutable_dag());
  response->set_backend(plan->backend);
  response->set_fallback_reason(plan->fallback_reason);
  response->set_raw_model_output(plan->raw_model_text);
  return grpc::Status::OK;
}

grpc::Status SubtaskServiceImpl::DescribeScene(grpc::ServerContext* context, const v1::DescribeSceneRequest* request,
                                               v1::DescribeSceneResponse* response) {
  absl::StatusOr<domain::SceneDescription> scene = domain::FromProto(request->scene(), "scene");
  if (!scene.ok()) return ToGrpcStatus(scene.status());
  absl::StatusOr<EncodedImage> image = ImageOf(request->observation(), request->has_observation());
  if (!image.ok()) return ToGrpcStatus(image.status());
  absl::StatusOr<SceneCaption> caption = [&] {
    metrics::ScopedTimer timer(BackendSeconds(backend_->Name(), "DescribeScene"));
    return backend_->DescribeScene(*image, *scene, BoundsOf(*context));
  }();
  if (!caption.ok()) return ToGrpcStatus(caption.status());
  response->set_caption(caption->text);
  response->set_backend(caption->backend);
  return grpc::Status::OK;
}

grpc::Status SubtaskServiceImpl::InferPrecedence(grpc::ServerContext* context,
                                                 const v1::InferPrecedenceRequest* request,
                                                 v1::InferPrecedenceResponse* response) {
  if (request->subtasks().empty()) return ToGrpcStatus(absl::InvalidArgumentError("subtasks: required"));
  std::vector<domain::Subtask> subtasks;
  for (int i = 0; i < request->subtasks_size(); ++i) {
    absl::StatusOr<domain::Subtask> s = domain::FromProto(request->subtasks(i), absl::StrCat("subtasks[", i, "]"));
    if (!s.ok()) return ToGrpcStatus(s.status());
    subtasks.push_back(std::move(*s));
  }
  absl::StatusOr<domain::SceneDescription> scene = domain::FromProto(request->scene(), "scene");
  if (!scene.ok()) return ToGrpcStatus(scene.status());
  absl::StatusOr<EncodedImage> image = ImageOf(request->observation(), request->has_observation());
  if (!image.ok()) return ToGrpcStatus(image.status());
  absl::StatusOr<SubtaskPlan> plan = [&] {
    metrics::ScopedTimer timer(BackendSeconds(backend_->Name(), "InferPrecedence"));
    return backend_->InferPrecedence(subtasks, *image, *scene, BoundsOf(*context));
  }();
  if (!plan.ok()) return ToGrpcStatus(plan.status());
  ToProto(*plan, response->mutable_dag());
  response->set_backend(plan->backend);
  return grpc::Status::OK;
}

}  // namespace exs2d::subtask
