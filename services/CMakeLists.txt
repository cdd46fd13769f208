# The five services, each self-contained in its folder.
file(GLOB _exs2d_service_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS _exs2d_service_dirs)
  get_filename_component(name ${dir} NAME)
  # EXS2D_ONLY_SERVICES (a developer option) limits the build to the listed services.
  if(EXS2D_ONLY_SERVICES AND NOT name IN_LIST EXS2D_ONLY_SERVICES)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
