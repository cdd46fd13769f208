# ServerRunner: what every ExS2D service binary runs (health, reflection, TLS/mTLS, token auth, limits,
# graceful shutdown). Also the generated grpc.health.v1 stubs, shared by services and tests.
exs2d_proto_library(AREA common NAME health_proto
  ROOT ${EXS2D_GRPC_PROTO_DIR}
  PROTOS grpc/health/v1/health.proto
  IMPORT_DIRS ${EXS2D_GRPC_PROTO_DIR}
  GRPC)

exs2d_cc_library(AREA common NAME server
  SRCS audit_interceptor.cc authenticated_service.cc health_service.cc peer_rate_limiter.cc server_runner.cc
    shutdown_signal.cc token_authenticator.cc validating_service.cc
  HDRS audit_interceptor.h authenticated_service.h health_service.h peer_rate_limiter.h server_runner.h
    shutdown_signal.h token_authenticator.h validating_service.h
  PUBLIC_DEPS exs2d::common::config exs2d::common::health_proto exs2d::common::validation gRPC::grpc++
    absl::status absl::statusor
    absl::strings absl::synchronization absl::time Threads::Threads
  PRIVATE_DEPS exs2d::common::grpc_status gRPC::grpc++_reflection spdlog::spdlog OpenSSL::Crypto)

if(EXS2D_BUILD_TESTS)
  # Test-only contract (TestService) and a wire mirror of grpc.reflection.v1alpha (see the .proto comment).
  exs2d_proto_library(AREA common NAME server_test_proto
    ROOT ${CMAKE_CURRENT_SOURCE_DIR}/test
    PROTOS server_test.proto reflection_mirror.proto
    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/test
    GRPC)
  exs2d_cc_library(AREA common NAME server_testing
    SRCS test/test_service.cc test/test_certificates.cc
    HDRS test/test_service.h test/test_certificates.h
    PUBLIC_DEPS exs2d::common::server_test_proto absl::status absl::statusor absl::synchronization
      absl::strings)
endif()

exs2d_cc_test(AREA common NAME server
  SRCS test/server_runner_test.cc test/health_service_test.cc test/peer_rate_limiter_test.cc
    test/token_authenticator_test.cc test/validating_service_test.cc
  DEPS exs2d::common::server exs2d::common::server_testing absl::strings spdlog::spdlog)

# Signals are process-wide: this binary installs the handler before any gRPC thread exists.
exs2d_cc_test(AREA common NAME server_signal
  SRCS test/shutdown_signal_test.cc
  DEPS exs2d::common::server exs2d::common::server_testing)
