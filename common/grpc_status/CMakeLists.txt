# absl::Status <-> grpc::Status, the single conversion point (CONVENTIONS.md, Errors).
exs2d_cc_library(AREA common NAME grpc_status
  SRCS grpc_status.cc
  HDRS grpc_status.h
  PUBLIC_DEPS absl::status gRPC::grpc++)

exs2d_cc_test(AREA common NAME grpc_status SRCS test/grpc_status_test.cc DEPS exs2d::common::grpc_status)
