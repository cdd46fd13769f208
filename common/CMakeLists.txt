# Shared libraries used by every service. Each subfolder is one library (or a few closely related ones).
file(GLOB _exs2d_common_subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS _exs2d_common_subdirs)
  get_filename_component(name ${dir} NAME)
  # EXS2D_ONLY_COMMON (a developer option) limits the build to the listed libraries.
  if(EXS2D_ONLY_COMMON AND NOT name IN_LIST EXS2D_ONLY_COMMON)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
