exs2d_cc_library(AREA orchestrator NAME task_store
  SRCS task_store.cc task_store_config.cc
  HDRS task_store.h task_store_config.h
  PUBLIC_DEPS exs2d::proto::orchestrator_v1 exs2d::common::config absl::statusor absl::synchronization absl::time
  PRIVATE_DEPS exs2d::common::status SQLite::SQLite3 absl::strings)

exs2d_cc_test(AREA orchestrator NAME task_store SRCS test/task_store_test.cc
  DEPS exs2d::orchestrator::task_store)
