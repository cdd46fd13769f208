# Soak command (tools/soak/soak.py) as a small test: the whole stack through tools/stack.sh, 4 sim tasks and
# 4 world cycles, RSS sampled after every 2 tasks. It proves the command runs and reports every process; the
# figures come from the full run (200 tasks, 200 world cycles) in results/soak/, never from this test.
if(NOT EXS2D_BUILD_TESTS)
  return()
endif()
foreach(binary exs2d_arm_gateway exs2d_grounding exs2d_coordinator exs2d_subtask_generator exs2d_orchestrator
        exs2d_health_probe)
  if(NOT TARGET ${binary})
    message(STATUS "${binary} is not a target yet: tools.soak_smoke test not added")
    return()
  endif()
endforeach()
add_test(NAME tools.soak_smoke
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/soak.py --build-dir ${PROJECT_BINARY_DIR} --tasks 4
    --world-cycles 4 --sample-every 2 --time-limit-s 180 --out ${CMAKE_CURRENT_BINARY_DIR}/soak_smoke.json
    --require-all-succeeded
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.soak_smoke PROPERTIES
  LABELS "integration"
  TIMEOUT 300
  RESOURCE_LOCK exs2d_stack
  ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR};EXS2D_CLIENT_STUB_DIR=${PROJECT_BINARY_DIR}/clients/python/stubs")
