# Generated protobuf/gRPC code: one library per proto package (CONVENTIONS.md). Includes mirror the package:
# #include "exs2d/arm/v1/arm_gateway.grpc.pb.h".
exs2d_proto_library(AREA proto NAME common_v1 GRPC
  PROTOS
    exs2d/common/v1/geometry.proto
    exs2d/common/v1/image.proto
    exs2d/common/v1/arm.proto
    exs2d/common/v1/end_effector.proto
    exs2d/common/v1/scene.proto
    exs2d/common/v1/subtask.proto)

exs2d_proto_library(AREA proto NAME arm_v1 GRPC
  PROTOS exs2d/arm/v1/arm_gateway.proto
  DEPS exs2d::proto::common_v1)

exs2d_proto_library(AREA proto NAME grounding_v1 GRPC
  PROTOS exs2d/grounding/v1/grounding.proto
  DEPS exs2d::proto::common_v1)

exs2d_proto_library(AREA proto NAME subtask_v1 GRPC
  PROTOS exs2d/subtask/v1/subtask_generator.proto
  DEPS exs2d::proto::common_v1)

exs2d_proto_library(AREA proto NAME coordination_v1 GRPC
  PROTOS exs2d/coordination/v1/coordination.proto
  DEPS exs2d::proto::common_v1)

exs2d_proto_library(AREA proto NAME orchestrator_v1 GRPC
  PROTOS exs2d/orchestrator/v1/orchestrator.proto
  DEPS exs2d::proto::arm_v1 exs2d::proto::coordination_v1 exs2d::proto::grounding_v1)

# The standard health and reflection stubs (from the grpc-proto package) are generated in common/server.
