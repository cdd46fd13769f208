# Helpers for tests that start service binaries as processes.
exs2d_cc_library(AREA tests NAME support
  SRCS service_process.cc
  HDRS service_process.h
  PUBLIC_DEPS absl::statusor absl::strings absl::time Threads::Threads)
