exs2d_cc_library(AREA common NAME domain
  SRCS scene.cc subtask.cc
  HDRS scene.h subtask.h
  PUBLIC_DEPS absl::status absl::statusor absl::strings)

exs2d_cc_test(AREA common NAME domain SRCS test/subtask_test.cc DEPS exs2d::common::domain)
