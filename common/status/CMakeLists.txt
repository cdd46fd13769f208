exs2d_cc_library(AREA common NAME status
  HDRS status_macros.h
  PUBLIC_DEPS absl::status absl::statusor absl::strings)
