// The gRPC adapter of exs2d.grounding.v1.GroundingService over a Grounder backend (grounder.h). Stateless per
// request: every call carries its observation and workspace, so replicas scale out behind a round-robin
// channel (docs/architecture.md §2, §8).
//
// Observation ids: DescribeScene keeps the decoded observation it was sent (ObservationStore, up to
// `observation_store_capacity`) and names it in DescribeSceneResponse.observation_id; a GroundSubtask that
// carries only that id grounds on the kept observation. An id this replica does not hold is
// FAILED_PRECONDITION (the caller sends the observation itself). A GroundSubtask that carries an observation
// also keeps it, so a caller falling back on this replica hits it next time.
//
// Readiness: the service is created before its backend (the server must listen first so health can say
// NOT_SERVING while models load); until SetGrounder is called, backend RPCs return UNAVAILABLE ("models are
// loading"). ComputeHeightmap needs no backend.
//
// Deadlines: the call's deadline (context->deadline(); none = infinite) is handed to the backend, which returns
// DEADLINE_EXCEEDED between stages once it has passed.
//
// Errors: absl::Status from conversions and the backend, converted once by ToGrpcStatus. INVALID_ARGUMENT
// names the field ("observation.color: required", "workspace: x_min_m must be below x_max_m", "queries[2]...").
//
// Thread-safety: gRPC's synchronous server runs each call on a worker of its bounded pool and calls these
// methods concurrently. The backend is const and thread-safe (grounder.h); the backend pointer is guarded by
// a mutex and copied (shared_ptr) per call, so SetGrounder may race with calls.
#ifndef EXS2D_SERVICES_GROUNDING_GROUNDING_SERVICE_H_
#define EXS2D_SERVICES_GROUNDING_GROUNDING_SERVICE_H_

#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "common/image/encoded_image.h"
#include "exs2d/grounding/v1/grounding.grpc.pb.h"
#include "services/grounding/grounder.h"
#include "services/grounding/observation_store.h"

namespace exs2d::grounding {

struct GroundingServiceOptions {
  ImageLimits image_limits;              // Decoded observation images.
  int max_queries = 64;                  // Detect: queries per request (the proto's documented bound).
  int64_t max_heightmap_pixels = int64_t{1024} * 1024;  // ComputeHeightmap grid size.
  int observation_store_capacity = 4;    // Decoded observations kept for observation_id (0 = off).
};

class GroundingServiceImpl final : public v1::GroundingService::Service {
 public:
  explicit GroundingServiceImpl(GroundingServiceOptions options = {});

  // Makes the backend available to every later call.
  void SetGrounder(std::shared_ptr<const Grounder> grounder);
  bool has_grounder() const;

  grpc::Status ComputeHeightmap(grpc::ServerContext* context, const v1::ComputeHeightmapRequest* request,
                                v1::ComputeHeightmapResponse* response) override;
  grpc::Status DescribeScene(grpc::ServerContext* context, const v1::DescribeSceneRequest* request,
                             v1::DescribeSceneResponse* response) override;
  grpc::Status Detect(grpc::ServerContext* context, const v1::DetectRequest* request,
                      v1::DetectResponse* response) override;
  grpc::Status Segment(grpc::ServerContext* context, const v1::SegmentRequest* request,
                       v1::SegmentResponse* response) override;
  grpc::Status GroundSubtask(grpc::ServerContext* context, const v1::GroundSubtaskRequest* request,
                             v1::GroundSubtaskResponse* response) override;

 private:
  absl::StatusOr<std::shared_ptr<const Grounder>> Backend() const;
  // The request's observation, decoded, or the kept one its observation_id names.
  absl::StatusOr<std::shared_ptr<const Observation>> RequestObservation(const v1::GroundSubtaskRequest& request);

  const GroundingServiceOptions options_;
  ObservationStore observations_;
  mutable absl::Mutex mutex_;
  std::shared_ptr<const Grounder> grounder_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_GROUNDING_SERVICE_H_
