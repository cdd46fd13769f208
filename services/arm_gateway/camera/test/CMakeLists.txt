# Tests of the camera pipeline: registration, median, staleness through injected frame sources, the session
# folder round trip (record then replay), and the registry. No video device is needed.
exs2d_cc_test(AREA arm_gateway NAME camera
  SRCS depth_registration_test.cc temporal_median_test.cc v4l2_camera_test.cc session_folder_test.cc
    camera_registry_test.cc
  DEPS exs2d::arm_gateway::camera opencv_imgcodecs absl::strings)
