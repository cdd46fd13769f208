# Orchestrator: the public ExecuteTask API, the closed ExS2D loop and the task store.
add_subdirectory(store)

exs2d_cc_library(AREA orchestrator NAME loop
  SRCS event_log.cc task_runner.cc task_manager.cc orchestrator_service.cc
  HDRS event_log.h task_runner.h task_manager.h orchestrator_service.h
  PUBLIC_DEPS exs2d::orchestrator::task_store exs2d::proto::orchestrator_v1 exs2d::proto::subtask_v1
    absl::statusor absl::synchronization absl::time
  PRIVATE_DEPS exs2d::common::grpc_status exs2d::common::logging exs2d::common::status exs2d::common::observation
    exs2d::common::image opencv_imgproc spdlog::spdlog
    absl::strings absl::str_format)

exs2d_cc_binary(NAME orchestrator
  SRCS main.cc
  DEPS exs2d::orchestrator::loop exs2d::common::service exs2d::common::client exs2d::common::status
    spdlog::spdlog absl::strings)

exs2d_cc_test(AREA orchestrator NAME service SRCS test/orchestrator_service_test.cc
  DEPS exs2d::orchestrator::loop exs2d::common::server)

exs2d_cc_test(AREA orchestrator NAME task_runner SRCS test/task_runner_test.cc
  DEPS exs2d::orchestrator::loop exs2d::common::image absl::strings absl::synchronization)
