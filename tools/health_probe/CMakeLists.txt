# exs2d_health_probe: asks a server's grpc.health.v1 service whether it is SERVING (container healthchecks,
# tools/stack.sh). Links only gRPC and the generated health stub so the runtime image stays small.
exs2d_cc_binary(NAME health_probe
  SRCS health_probe_main.cc
  DEPS exs2d::common::health_proto gRPC::grpc++)

exs2d_cc_test(AREA tools NAME health_probe
  SRCS test/health_probe_test.cc
  DEPS exs2d::common::server exs2d::common::server_testing absl::strings)
if(TARGET exs2d_tools_health_probe_test)
  add_dependencies(exs2d_tools_health_probe_test exs2d_health_probe)
endif()
