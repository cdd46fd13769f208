# Grounding scale-out bench (tools/scaleout_bench/scaleout_bench.py) and its kill-one-replica property as a
# test: 2 grounding processes behind one round-robin target, one SIGKILLed during a bounded load; every call
# must succeed through the channel's UNAVAILABLE retries. Needs exs2d_grounding, exs2d_arm_gateway (the
# observation comes from a simulated Capture) and exs2d_health_probe.
if(NOT EXS2D_BUILD_TESTS)
  return()
endif()
# Registered once every service binary it starts is a target (services/ is added before this folder).
foreach(binary exs2d_grounding exs2d_arm_gateway)
  if(NOT TARGET ${binary})
    message(STATUS "${binary} is not a target yet: tools.grounding_kill_one_replica test not added")
    return()
  endif()
endforeach()
add_test(NAME tools.grounding_kill_one_replica
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scaleout_bench.py
    --build-dir ${PROJECT_BINARY_DIR} --counts= --kill-one --kill-replicas 2 --calls 48 --concurrency 4
    --time-limit-s 60 --check
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.grounding_kill_one_replica PROPERTIES
  LABELS "integration;slow"
  TIMEOUT 240
  RESOURCE_LOCK exs2d_stack
  ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR};EXS2D_CLIENT_STUB_DIR=${PROJECT_BINARY_DIR}/clients/python/stubs")
