# Orchestrator: the public ExecuteTask API, the closed ExS2D loop and the task store.
add_subdirectory(store)

# Task recordings: the MCAP writer (from the spec) and the recorder behind the loop's one-line hooks.
exs2d_cc_library(AREA orchestrator NAME recording
  SRCS recording/mcap_writer.cc recording/task_recorder.cc recording/mcap_task_recorder.cc
  HDRS recording/mcap_writer.h recording/task_recorder.h recording/mcap_task_recorder.h
  PUBLIC_DEPS exs2d::proto::orchestrator_v1 absl::status absl::statusor absl::strings
  PRIVATE_DEPS exs2d::common::image spdlog::spdlog absl::time PkgConfig::ZSTD)

exs2d_cc_test(AREA orchestrator NAME recording
  SRCS recording/test/mcap_writer_test.cc recording/test/mcap_task_recorder_test.cc
  DEPS exs2d::orchestrator::recording exs2d::common::image PkgConfig::ZSTD)

# The live web console on the metrics HTTP port (console/task_console.h).
exs2d_cc_library(AREA orchestrator NAME console
  SRCS console/task_console.cc console/console_page.cc
  HDRS console/task_console.h
  PUBLIC_DEPS exs2d::orchestrator::task_store exs2d::common::metrics
  PRIVATE_DEPS exs2d::orchestrator::recording absl::strings)

exs2d_cc_test(AREA orchestrator NAME console
  SRCS console/test/task_console_test.cc
  DEPS exs2d::orchestrator::console PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json)

exs2d_cc_library(AREA orchestrator NAME loop
  SRCS event_log.cc task_runner.cc task_manager.cc orchestrator_service.cc task_event_metrics.cc group_check.cc
  HDRS event_log.h task_runner.h task_manager.h orchestrator_service.h task_event_metrics.h group_check.h
  PUBLIC_DEPS exs2d::orchestrator::task_store exs2d::proto::orchestrator_v1 exs2d::proto::subtask_v1
    exs2d::common::metrics
    absl::statusor absl::synchronization absl::time
  PRIVATE_DEPS exs2d::common::angles exs2d::common::grpc_status exs2d::common::logging exs2d::common::status exs2d::common::observation
    exs2d::common::client exs2d::common::tracing exs2d::orchestrator::recording
    exs2d::common::image opencv_imgproc spdlog::spdlog
    absl::strings absl::str_format)

exs2d_cc_binary(NAME orchestrator
  SRCS main.cc
  DEPS exs2d::orchestrator::loop exs2d::orchestrator::console exs2d::orchestrator::recording exs2d::common::service exs2d::common::client exs2d::common::status
    spdlog::spdlog absl::strings)

exs2d_cc_test(AREA orchestrator NAME service SRCS test/orchestrator_service_test.cc
  DEPS exs2d::orchestrator::loop exs2d::common::server)

exs2d_cc_test(AREA orchestrator NAME group_check SRCS test/group_check_test.cc DEPS exs2d::orchestrator::loop)

exs2d_cc_test(AREA orchestrator NAME task_runner SRCS test/task_runner_test.cc
  DEPS exs2d::orchestrator::loop exs2d::common::image absl::strings absl::synchronization)
