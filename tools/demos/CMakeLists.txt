# Single-arm demonstrations (issue 14 point 1): exs2d_record_demos records the simulated cell's scripted oracle
# into an exs2d-demos dataset (common/demos); exs2d_check_demos checks any such dataset.
exs2d_cc_binary(NAME check_demos
  SRCS check_demos_main.cc
  DEPS exs2d::common::demos absl::flags absl::flags_parse)

if(TARGET exs2d_arm_gateway_service AND TARGET exs2d_arm_gateway_sim_test_util)
  exs2d_cc_library(AREA demos NAME recorder
    SRCS oracle_demonstrator.cc demo_recorder.cc
    HDRS oracle_demonstrator.h demo_recorder.h
    PUBLIC_DEPS exs2d::common::demos exs2d::arm_gateway::sim exs2d::arm_gateway::sim_test_util exs2d::sim::tasks
      absl::statusor
    PRIVATE_DEPS exs2d::arm_gateway::service exs2d::arm_gateway::sim_tasks exs2d::arm_gateway::sim_cell
      exs2d::common::cell exs2d::common::cell_model exs2d::common::observation exs2d::common::status
      exs2d::proto::arm_v1 absl::str_format absl::strings absl::synchronization absl::time Threads::Threads)

  exs2d_cc_binary(NAME record_demos
    SRCS record_demos_main.cc
    DEPS exs2d::demos::recorder exs2d::common::demos exs2d::sim::tasks absl::flags absl::flags_parse absl::strings
      absl::str_format)

  exs2d_cc_test(AREA demos NAME recorder
    SRCS test/demo_recorder_test.cc
    DEPS exs2d::demos::recorder exs2d::common::demos exs2d::sim::tasks opencv_core absl::strings
    TIMEOUT 300)

  # The two binaries end to end: record one stack-blocks-in-zone demonstration, check it, and refuse damage.
  if(EXS2D_BUILD_TESTS)
    add_test(NAME demos.record_and_check_binaries
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/record_and_check_test.sh ${PROJECT_BINARY_DIR}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(demos.record_and_check_binaries PROPERTIES LABELS unit TIMEOUT 300
      ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR}")
  endif()
else()
  message(STATUS "arm gateway sim backend not built: exs2d_record_demos not added")
endif()
