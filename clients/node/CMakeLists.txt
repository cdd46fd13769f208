# Node.js client test against the running services (tools/stack.sh). Needs node and the packages of
# package-lock.json (./exs2d deps runs `npm ci` here); skipped at configure time without them.
if(NOT EXS2D_BUILD_TESTS)
  return()
endif()
# Registered once every service binary it starts is a target (services/ is added before this folder).
foreach(binary exs2d_orchestrator exs2d_coordinator exs2d_grounding exs2d_subtask_generator exs2d_arm_gateway)
  if(NOT TARGET ${binary})
    message(STATUS "${binary} is not a target yet: clients.node test not added")
    return()
  endif()
endforeach()
find_program(EXS2D_NODE node)
if(NOT EXS2D_NODE)
  message(STATUS "node not found: clients.node test not added")
  return()
endif()
add_test(NAME clients.node
  COMMAND ${EXS2D_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/test/
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(clients.node PROPERTIES
  LABELS integration
  TIMEOUT 420
  RESOURCE_LOCK exs2d_stack
  ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR}")
