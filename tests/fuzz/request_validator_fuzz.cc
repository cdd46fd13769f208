// libFuzzer target: any bytes, parsed as the request of one of the project's RPCs (picked by the first
// byte), then RequestValidator::Validate with the project's table. Checks: no crash or sanitizer report; a
// request that passes has no unknown fields left, and validating it again passes (stripping is idempotent).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "common/validation/exs2d_request_limits.h"
#include "exs2d/arm/v1/arm_gateway.pb.h"
#include "exs2d/coordination/v1/coordination.pb.h"
#include "exs2d/grounding/v1/grounding.pb.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"
#include "exs2d/subtask/v1/subtask_generator.pb.h"

namespace {

std::vector<const google::protobuf::Descriptor*> RequestTypes() {
  std::vector<const google::protobuf::Descriptor*> types;
  for (const google::protobuf::FileDescriptor* file :
       {exs2d::arm::v1::ListArmsRequest::descriptor()->file(), exs2d::grounding::v1::DetectRequest::descriptor()->file(),
        exs2d::subtask::v1::GenerateSubtasksRequest::descriptor()->file(),
        exs2d::coordination::v1::PlanRoundRequest::descriptor()->file(),
        exs2d::orchestrator::v1::ExecuteTaskRequest::descriptor()->file()}) {
    const google::protobuf::ServiceDescriptor* service = file->service(0);
    for (int i = 0; i < service->method_count(); ++i) types.push_back(service->method(i)->input_type());
  }
  return types;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::vector<const google::protobuf::Descriptor*> types = RequestTypes();
  static const auto validator = exs2d::validation::Exs2dRequestValidator();
  if (size == 0) return 0;
  const google::protobuf::Message* prototype =
      google::protobuf::MessageFactory::generated_factory()->GetPrototype(types[data[0] % types.size()]);
  std::unique_ptr<google::protobuf::Message> request(prototype->New());
  if (!request->ParseFromArray(data + 1, static_cast<int>(size - 1))) return 0;
  if (validator->Validate(*request).ok()) {
    if (!request->GetReflection()->GetUnknownFields(*request).empty()) std::abort();
    if (!validator->Validate(*request).ok()) std::abort();
  }
  return 0;
}
