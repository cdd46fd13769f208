#include "services/grounding/grounding_service.h"

#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/client/call_context.h"
#include "common/domain_proto/proto_domain.h"
#include "common/grpc_status/grpc_status.h"
#include "common/metrics/metric_registry.h"
#include "common/metrics/scoped_timer.h"
#include "common/status/status_macros.h"
#include "services/grounding/grounding_conversions.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/heightmap.h"
#include "spdlog/spdlog.h"

namespace exs2d::grounding {
namespace {

// Every RPC body returns absl::Status; the adapter converts exactly once.
grpc::Status Finish(absl::string_view rpc, const absl::Status& status) {
  if (!status.ok()) spdlog::debug("{}: {}", std::string(rpc), status.ToString());
  return ToGrpcStatus(status);
}

// Time spent in the backend itself (the model's inference for `model`), apart from decoding and the RPC.
metrics::Histogram& BackendSeconds(absl::string_view backend, absl::string_view operation) {
  static metrics::MetricFamily<metrics::Histogram>& family = metrics::MetricRegistry::Default().AddHistogram(
      "exs2d_grounding_backend_seconds", "Time in the grounding backend per operation, seconds.",
      {"backend", "operation"}, metrics::LatencyBucketsSeconds());
  return family.WithLabels({std::string(backend), std::string(operation)});
}

}  // namespace

GroundingServiceImpl::GroundingServiceImpl(GroundingServiceOptions options)
    : options_(std::move(options)), observations_(options_.observation_store_capacity) {}

void GroundingServiceImpl::SetGrounder(std::shared_ptr<const Grounder> grounder) {
  absl::MutexLock lock(&mutex_);
  grounder_ = std::move(grounder);
}

bool GroundingServiceImpl::has_grounder() const {
  absl::MutexLock lock(&mutex_);
  return grounder_ != nullptr;
}

absl::StatusOr<std::shared_ptr<const Grounder>> GroundingServiceImpl::Backend() const {
  absl::MutexLock lock(&mutex_);
  if (grounder_ == nullptr) return absl::UnavailableError("grounding backend is not ready: models are loading");
  return grounder_;
}

grpc::Status GroundingServiceImpl::ComputeHeightmap(grpc::ServerContext*, const v1::ComputeHeightmapRequest* request,
                                                    v1::ComputeHeightmapResponse* response) {
  const absl::Status status = [&]() -> absl::Status {
    ASSIGN_OR_RETURN(Observation observation,
                     ObservationFromProto(request->observation(), "observation", options_.image_limits));
    ASSIGN_OR_RETURN(WorkspaceBounds workspace, WorkspaceFromProto(request->workspace(), "workspace"));
    const double pixel = request->pixel_size_m() == 0.0 ? kRavensPixelSizeM : request->pixel_size_m();
    if (!(pixel >= 1e-4 && pixel <= 0.1)) {
      return absl::InvalidArgumentError("pixel_size_m: must be 0 (Ravens default) or in [0.0001, 0.1] m");
    }
    absl::StatusOr<HeightmapGeometry> grid = HeightmapGeometry::Create(workspace, pixel);
    if (!grid.ok()) return absl::InvalidArgumentError(absl::StrCat("workspace: ", grid.status().message()));
    if (static_cast<int64_t>(grid->rows()) * grid->cols() > options_.max_heightmap_pixels) {
      return absl::InvalidArgumentError(absl::StrCat("workspace: a ", grid->cols(), "x", grid->rows(),
                                                     " heightmap exceeds the limit of ",
                                                     options_.max_heightmap_pixels, " pixels"));
    }
    ASSIGN_OR_RETURN(Heightmap heightmap, ::exs2d::grounding::ComputeHeightmap(observation, *grid));
    ASSIGN_OR_RETURN(*response, HeightmapToProto(heightmap));
    return absl::OkStatus();
  }();
  return Finish("ComputeHeightmap", status);
}

grpc::Status GroundingServiceImpl::DescribeScene(grpc::ServerContext* context, const v1::DescribeSceneRequest* request,
                                                 v1::DescribeSceneResponse* response) {
  const absl::Status status = [&]() -> absl::Status {
    const CallCancellation cancellation([context] { return context->IsCancelled(); });
    ASSIGN_OR_RETURN(Observation decoded,
                     ObservationFromProto(request->observation(), "observation", options_.image_limits));
    ASSIGN_OR_RETURN(WorkspaceBounds workspace, WorkspaceFromProto(request->workspace(), "workspace"));
    ASSIGN_OR_RETURN(std::shared_ptr<const Grounder> grounder, Backend());
    auto observation = std::make_shared<const Observation>(std::move(decoded));
    metrics::ScopedTimer timer(BackendSeconds(grounder->backend_name(), "DescribeScene"));
    ASSIGN_OR_RETURN(SceneResult scene, grounder->DescribeScene(*observation, workspace, CallDeadline(*context)));
    *response->mutable_scene() = domain::ToProto(scene.scene);
    if (request->include_masks()) {
      for (size_t i = 0; i < scene.masks.size() && i < scene.scene.objects.size(); ++i) {
        *response->add_masks() = MaskToProto(scene.masks[i], scene.scene.objects[i].id);
      }
    }
    response->set_pixel_size_m(grounder->pixel_size_m());
    if (observations_.enabled()) {
      std::string id = ObservationIdOf(request->observation());
      observations_.Put(id, std::move(observation));
      response->set_observation_id(std::move(id));
    }
    return absl::OkStatus();
  }();
  return Finish("DescribeScene", status);
}

grpc::Status GroundingServiceImpl::Detect(grpc::ServerContext* context, const v1::DetectRequest* request,
                                          v1::DetectResponse* response) {
  const absl::Status status = [&]() -> absl::Status {
    const CallCancellation cancellation([context] { return context->IsCancelled(); });
    ASSIGN_OR_RETURN(Observation observation,
                     ObservationFromProto(request->observation(), "observation", options_.image_limits));
    ASSIGN_OR_RETURN(WorkspaceBounds workspace, WorkspaceFromProto(request->workspace(), "workspace"));
    if (request->queries().empty())
      return absl::InvalidArgumentError("queries: at least one text query is required");
    if (request->queries_size() > options_.max_queries) {
      return absl::InvalidArgumentError(
          absl::StrCat("queries: ", request->queries_size(), " queries, at most ", options_.max_queries));
    }
    std::vector<std::string> queries;
    for (int i = 0; i < request->queries_size(); ++i) {
      if (request->queries(i).empty())
        return absl::InvalidArgumentError(absl::StrCat("queries[", i, "]: empty"));
      queries.push_back(request->queries(i));
    }
    if (!(request->min_score() >= 0.0 && request->min_score() <= 1.0)) {
      return absl::InvalidArgumentError("min_score: must be in [0, 1]");
    }
    ASSIGN_OR_RETURN(std::shared_ptr<const Grounder> grounder, Backend());
    metrics::ScopedTimer timer(BackendSeconds(grounder->backend_name(), "Detect"));
    ASSIGN_OR_RETURN(std::vector<Detection> detections,
                     grounder->Detect(observation, workspace, queries, CallDeadline(*context)));
    for (const Detection& d : detections) {
      if (d.score >= request->min_score()) *response->add_detections() = DetectionToProto(d);
    }
    return absl::OkStatus();
  }();
  return Finish("Detect", status);
}

grpc::Status GroundingServiceImpl::Segment(grpc::ServerContext* context, const v1::SegmentRequest* request,
                                           v1::SegmentResponse* response) {
  const absl::Status status = [&]() -> absl::Status {
    const CallCancellation cancellation([context] { return context->IsCancelled(); });
    ASSIGN_OR_RETURN(Observation observation,
                     ObservationFromProto(request->observation(), "observation", options_.image_limits));
    ASSIGN_OR_RETURN(WorkspaceBounds workspace, WorkspaceFromProto(request->workspace(), "workspace"));
    if (!request->has_box()) return absl::InvalidArgumentError("box: required");
    ASSIGN_OR_RETURN(cv::Rect box, BoxFromProto(request->box(), "box"));
    ASSIGN_OR_RETURN(std::shared_ptr<const Grounder> grounder, Backend());
    metrics::ScopedTimer timer(BackendSeconds(grounder->backend_name(), "Segment"));
    ASSIGN_OR_RETURN(SegmentResult segment, grounder->Segment(observation, workspace, box, CallDeadline(*context)));
    *response->mutable_mask() = MaskToProto(segment.mask, segment.object_id);
    response->set_score(segment.score);
    return absl::OkStatus();
  }();
  return Finish("Segment", status);
}

absl::StatusOr<std::shared_ptr<const Observation>> GroundingServiceImpl::RequestObservation(
    const v1::GroundSubtaskRequest& request) {
  if (request.has_observation() || request.observation_id().empty()) {
    ASSIGN_OR_RETURN(Observation decoded,
                     ObservationFromProto(request.observation(), "observation", options_.image_limits));
    auto observation = std::make_shared<const Observation>(std::move(decoded));
    if (observations_.enabled()) observations_.Put(ObservationIdOf(request.observation()), observation);
    return observation;
  }
  std::shared_ptr<const Observation> kept = observations_.Find(request.observation_id());
  if (kept == nullptr) {
    return absl::FailedPreconditionError(
        absl::StrCat("observation_id: \"", request.observation_id(),
                     "\" is not held by this replica (evicted, or described elsewhere); send the observation"));
  }
  return kept;
}

grpc::Status GroundingServiceImpl::GroundSubtask(grpc::ServerContext* context, const v1::GroundSubtaskRequest* request,
                                                 v1::GroundSubtaskResponse* response) {
  const absl::Status status = [&]() -> absl::Status {
    const CallCancellation cancellation([context] { return context->IsCancelled(); });
    ASSIGN_OR_RETURN(std::shared_ptr<const Observation> observation, RequestObservation(*request));
    ASSIGN_OR_RETURN(WorkspaceBounds workspace, WorkspaceFromProto(request->workspace(), "workspace"));
    // The copy shares the kept pixel buffers (cv::Mat headers); grounding never writes them.
    ASSIGN_OR_RETURN(GroundSubtaskRequest grounding,
                     GroundSubtaskFromProto(*request, *observation, workspace, CallDeadline(*context)));
    ASSIGN_OR_RETURN(std::shared_ptr<const Grounder> grounder, Backend());
    absl::StatusOr<GroundingResult> grounded = [&] {
      metrics::ScopedTimer timer(BackendSeconds(grounder->backend_name(), "GroundSubtask"));
      return grounder->GroundSubtask(grounding);
    }();
    ASSIGN_OR_RETURN(GroundingResult result, std::move(grounded));
    *response = GroundSubtaskToProto(result, grounding.subtask.id, grounder->backend_name());
    return absl::OkStatus();
  }();
  return Finish("GroundSubtask", status);
}

}  // namespace exs2d::grounding
