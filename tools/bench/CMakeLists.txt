# exs2d_bench: the ExS2D benchmark (issue 8, docs/benchmarks.md). The aggregation (summary, targets, report,
# chart) is a library tested on synthetic episode records; the gRPC episode client and the binary run the real
# episodes through the orchestrator (tools/bench.sh starts the services around it).
exs2d_cc_library(AREA bench NAME report
  SRCS bench_config.cc episode_record.cc summary.cc target_check.cc markdown_report.cc rounds_chart.cc
    summary_json.cc bench_runner.cc fewshot.cc merge.cc
  HDRS bench_config.h episode_record.h summary.h target_check.h markdown_report.h rounds_chart.h run_info.h
    summary_json.h bench_runner.h fewshot.h merge.h paper_tables.h
  PUBLIC_DEPS exs2d::coordinator::scheduling exs2d::grounding::api nlohmann_json::nlohmann_json opencv_core
    absl::status absl::statusor absl::strings absl::time
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs absl::str_format absl::synchronization Threads::Threads)

exs2d_cc_library(AREA bench NAME episode_client
  SRCS episode_client.cc
  HDRS episode_client.h
  PUBLIC_DEPS exs2d::bench::report absl::statusor
  PRIVATE_DEPS exs2d::proto::orchestrator_v1 gRPC::grpc++ absl::strings absl::time)

# The physical rounds bound of an episode (the sim's ground truth and the coordinator's reach test).
exs2d_cc_library(AREA bench NAME physical_bound
  SRCS physical_bound.cc reach_bound_analytic.cc
  HDRS physical_bound.h reach_bound_analytic.h
  PUBLIC_DEPS exs2d::common::cell_model exs2d::common::robot exs2d::common::domain exs2d::coordinator::motion
    absl::statusor absl::strings
  PRIVATE_DEPS exs2d::coordinator::motion exs2d::coordinator::motion_family_scenes exs2d::sim::tasks)

exs2d_cc_binary(NAME bench
  SRCS bench_main.cc
  DEPS exs2d::bench::report exs2d::bench::episode_client exs2d::bench::physical_bound absl::synchronization
    absl::flags absl::flags_parse absl::strings
    absl::str_format absl::time nlohmann_json::nlohmann_json)

exs2d_cc_test(AREA bench NAME report
  SRCS test/bench_config_test.cc test/episode_record_test.cc test/summary_test.cc test/target_check_test.cc
    test/markdown_report_test.cc test/rounds_chart_test.cc test/bench_runner_test.cc test/fewshot_test.cc test/merge_test.cc
  DEPS exs2d::bench::report opencv_imgcodecs absl::strings absl::time)
exs2d_cc_test(AREA bench NAME physical_bound SRCS test/physical_bound_test.cc DEPS exs2d::bench::physical_bound)

# Smoke test of the real thing: starts the five services (tools/stack.sh), runs a 1-episode-per-family,
# 3-mode bench against them and checks that episodes.jsonl, summary.json, report.md and rounds_chart.png are
# produced and well-formed. Registered once every service binary is a target (services/ is added before tools/;
# exs2d_health_probe, which tools/stack.sh also needs, is in tools/health_probe, added after this folder).
if(EXS2D_BUILD_TESTS)
  set(_bench_smoke_ready TRUE)
  foreach(binary exs2d_arm_gateway exs2d_coordinator exs2d_grounding exs2d_subtask_generator exs2d_orchestrator)
    if(NOT TARGET ${binary})
      set(_bench_smoke_ready FALSE)
    endif()
  endforeach()
  if(_bench_smoke_ready)
    add_test(NAME tools.bench_smoke
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/bench_smoke_test.sh ${PROJECT_BINARY_DIR}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(tools.bench_smoke PROPERTIES
      LABELS "integration;slow"
      TIMEOUT 300
      RESOURCE_LOCK exs2d_stack
      ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR}")
    # tools/bench.sh --grounder=oracle end to end: the flag reaches the grounding service and every output.
    add_test(NAME tools.bench_grounder
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/bench_grounder_test.sh ${PROJECT_BINARY_DIR}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(tools.bench_grounder PROPERTIES
      LABELS "integration"
      TIMEOUT 300
      RESOURCE_LOCK exs2d_stack
      ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR}")
  else()
    message(STATUS "a service binary is not a target yet: tools.bench_smoke test not added")
  endif()
endif()
