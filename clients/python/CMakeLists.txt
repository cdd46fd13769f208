# Python client (exs2d_client) test against the running services (tools/stack.sh), with Debian's
# python3-grpcio. Stubs are generated from proto/ at test time into the build tree.
if(NOT EXS2D_BUILD_TESTS)
  return()
endif()
# Registered once every service binary it starts is a target (services/ is added before this folder).
foreach(binary exs2d_orchestrator exs2d_coordinator exs2d_grounding exs2d_subtask_generator exs2d_arm_gateway)
  if(NOT TARGET ${binary})
    message(STATUS "${binary} is not a target yet: clients.python test not added")
    return()
  endif()
endforeach()
add_test(NAME clients.python
  COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/tests -v
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(clients.python PROPERTIES
  LABELS integration
  TIMEOUT 420
  # One stack at a time on a small machine (the Node.js client test starts one too).
  RESOURCE_LOCK exs2d_stack
  ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR};EXS2D_CLIENT_STUB_DIR=${PROJECT_BINARY_DIR}/clients/python/stubs")
