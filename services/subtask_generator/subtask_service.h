// The gRPC adapter of exs2d.subtask.v1.SubtaskService over a SubtaskBackend (rules or vlm). Converts, checks
// what the wire can get wrong (empty instruction, undecodable observation, malformed scene) and hands the
// deadline of the call to the backend. No planning logic here.
//
// Thread-safety: the backend is thread-safe; gRPC calls methods concurrently.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_SUBTASK_SERVICE_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_SUBTASK_SERVICE_H_

#include <memory>

#include "exs2d/subtask/v1/subtask_generator.grpc.pb.h"
#include "services/subtask_generator/subtask_backend.h"

namespace exs2d::subtask {

class SubtaskServiceImpl final : public v1::SubtaskService::Service {
 public:
  explicit SubtaskServiceImpl(std::unique_ptr<SubtaskBackend> backend) : backend_(std::move(backend)) {}

  grpc::Status GenerateSubtasks(grpc::ServerContext* context, const v1::GenerateSubtasksRequest* request,
                                v1::GenerateSubtasksResponse* response) override;
  grpc::Status DescribeScene(grpc::ServerContext* context, const v1::DescribeSceneRequest* request,
                             v1::DescribeSceneResponse* response) override;
  grpc::Status InferPrecedence(grpc::ServerContext* context, const v1::InferPrecedenceRequest* request,
                               v1::InferPrecedenceResponse* response) override;

 private:
  std::unique_ptr<SubtaskBackend> backend_;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_SUBTASK_SERVICE_H_
