# exs2dctl: the C++ command-line client of the public API.
exs2d_cc_binary(NAME ctl
  SRCS exs2dctl.cc
  DEPS exs2d::proto::orchestrator_v1 exs2d::common::client absl::flags absl::flags_parse absl::flags_usage
    absl::strings absl::str_format)
set_target_properties(exs2d_ctl PROPERTIES OUTPUT_NAME exs2dctl)

# exs2dctl tested as a user runs it, against a real stack (clients/cpp/test/exs2dctl_test.sh).
if(EXS2D_BUILD_TESTS)
  add_test(NAME clients.exs2dctl
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/exs2dctl_test.sh ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(clients.exs2dctl PROPERTIES
    LABELS "integration"
    TIMEOUT 300
    RESOURCE_LOCK exs2d_stack)
endif()
