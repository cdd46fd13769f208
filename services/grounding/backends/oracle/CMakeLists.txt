# Oracle grounding backend: the simulated world's ground truth through the arm gateway (GetWorldTruth), the
# paper's "with oracle (perfect upstream predictions)" row. No image processing.
exs2d_cc_library(AREA grounding NAME oracle
  SRCS oracle_config.cc oracle_grounder.cc
  HDRS oracle_config.h oracle_grounder.h
  PUBLIC_DEPS exs2d::grounding::api exs2d::grounding::perception exs2d::proto::arm_v1 exs2d::common::config
    exs2d::common::client absl::status absl::statusor
  PRIVATE_DEPS exs2d::common::service exs2d::common::domain_proto exs2d::common::grpc_status exs2d::common::status
    exs2d::sim::tasks gRPC::grpc++ absl::strings absl::time)

# On a real sim scene: the arm gateway service with the sim backend in-process on loopback port 0.
if(TARGET exs2d_arm_gateway_service)
  exs2d_cc_test(AREA grounding NAME oracle SRCS test/oracle_grounder_test.cc
    DEPS exs2d::grounding::oracle exs2d::arm_gateway::service exs2d::common::cell exs2d::common::domain_proto
      exs2d::sim::tasks exs2d::common::server_testing gRPC::grpc++)
endif()
