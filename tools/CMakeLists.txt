# Operational tools: the health probe (containers, tools/stack.sh), the grounding scale-out bench, the camera
# calibration (calibrate/) and the kinesthetic demonstration recorder (kinesthetic/). Every
# subfolder with a CMakeLists.txt is added.
file(GLOB _exs2d_tool_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS _exs2d_tool_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
