# Arm gateway service: one robot cell behind one API (DESIGN §2). The interface is arm_backend.h; backends
# live in backends/<name>/, the safety layer in safety/, the simulated task families in tasks/, the shared
# backend conformance suite in test/.
foreach(dir tasks safety backends/fake backends/sim backends/elephant test)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
