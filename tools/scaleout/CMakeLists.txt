# The grounding scale-out load generator (issue 18 point 5; README.md): closed-loop GroundSubtask calls by
# observation_id over one or more replicas, per-replica counts from their /metrics, JSON out.
exs2d_cc_library(AREA scaleout NAME load_generator
  SRCS closed_loop_load.cc rpc_counts.cc
  HDRS closed_loop_load.h rpc_counts.h
  PUBLIC_DEPS exs2d::proto::grounding_v1 gRPC::grpc++ absl::statusor absl::time absl::strings
  PRIVATE_DEPS PkgConfig::CPP_HTTPLIB absl::synchronization absl::status)

exs2d_cc_test(AREA scaleout NAME rpc_counts SRCS test/rpc_counts_test.cc
  DEPS exs2d::scaleout::load_generator exs2d::common::metrics)

exs2d_cc_binary(NAME scaleout_load
  SRCS scaleout_main.cc
  DEPS exs2d::scaleout::load_generator exs2d::proto::arm_v1 exs2d::proto::grounding_v1 exs2d::common::client
    nlohmann_json::nlohmann_json absl::flags absl::flags_parse absl::strings absl::time)

# Smoke: two grounding replicas on loopback (port 0, metrics on free ports), a few calls each way, the JSON
# checked for shape and for every call landing on a replica; no timing assertion.
if(EXS2D_BUILD_TESTS AND TARGET exs2d_grounding AND TARGET exs2d_arm_gateway)
  add_test(NAME tools.scaleout_smoke
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/scaleout_smoke_test.sh ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(tools.scaleout_smoke PROPERTIES
    LABELS "integration"
    TIMEOUT 120
    ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
