# The hardware cell's camera behind one interface (camera.h) and its implementations (see README.md).
exs2d_cc_library(AREA arm_gateway NAME camera_interface
  HDRS camera.h
  PUBLIC_DEPS exs2d::common::domain exs2d::common::rgbd_observation opencv_core Eigen3::Eigen absl::statusor absl::time)

set(_exs2d_camera_srcs depth_registration.cc temporal_median.cc v4l2_camera.cc opencv_frame_source.cc
    session_folder.cc replay_camera.cc recording_camera.cc camera_registry.cc)
set(_exs2d_camera_hdrs depth_registration.h temporal_median.h frame_source.h v4l2_camera.h opencv_frame_source.h
    session_folder.h replay_camera.h recording_camera.h camera_registry.h)
if(TARGET realsense2::realsense2)
  list(APPEND _exs2d_camera_srcs realsense_camera.cc)
  list(APPEND _exs2d_camera_hdrs realsense_camera.h)
endif()

exs2d_cc_library(AREA arm_gateway NAME camera
  SRCS ${_exs2d_camera_srcs}
  HDRS ${_exs2d_camera_hdrs}
  PUBLIC_DEPS exs2d::arm_gateway::camera_interface exs2d::common::cell opencv_core opencv_videoio
    absl::synchronization absl::time
  PRIVATE_DEPS exs2d::common::backend_registry exs2d::common::status opencv_imgproc opencv_imgcodecs yaml-cpp absl::strings
    absl::str_format)
if(TARGET realsense2::realsense2)
  target_link_libraries(exs2d_arm_gateway_camera PRIVATE realsense2::realsense2)
  target_compile_definitions(exs2d_arm_gateway_camera PUBLIC EXS2D_HAVE_LIBREALSENSE=1)
  message(STATUS "arm gateway: librealsense2 found, camera driver 'librealsense' built")
else()
  message(STATUS "arm gateway: librealsense2 not found, camera driver 'librealsense' not built")
endif()

if(EXS2D_BUILD_TESTS)
  add_subdirectory(test)
endif()
