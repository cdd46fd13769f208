# common/domain <-> exs2d.common.v1 conversions (kept apart so common/domain stays free of protobuf).
exs2d_cc_library(AREA common NAME domain_proto
  SRCS proto_domain.cc
  HDRS proto_domain.h
  PUBLIC_DEPS exs2d::common::domain exs2d::proto::common_v1 absl::statusor
  PRIVATE_DEPS exs2d::common::status absl::strings)

exs2d_cc_test(AREA common NAME domain_proto SRCS test/proto_domain_test.cc DEPS exs2d::common::domain_proto)
