# Cell configuration (YAML -> typed, validated struct), the cell's kinematic/collision model built from it,
# and the reachability map tool.
exs2d_cc_library(AREA common NAME cell
  SRCS cell_config.cc safety_envelope.cc
  HDRS cell_config.h safety_envelope.h
  PUBLIC_DEPS exs2d::common::camera_intrinsics Eigen3::Eigen absl::status absl::statusor absl::strings
  PRIVATE_DEPS exs2d::common::status yaml-cpp absl::str_format)

exs2d_cc_library(AREA common NAME cell_model
  SRCS cell_model.cc reachability_map.cc scene_obstacles.cc
  HDRS cell_model.h reachability_map.h scene_obstacles.h
  PUBLIC_DEPS exs2d::common::cell exs2d::common::robot exs2d::common::domain
  PRIVATE_DEPS exs2d::common::status)

exs2d_cc_binary(NAME reachability_map
  SRCS tools/reachability_map_main.cc
  DEPS exs2d::common::cell_model absl::strings absl::str_format ${OpenCV_LIBS})

exs2d_cc_test(AREA common NAME cell_config
  SRCS test/cell_config_test.cc
  DEPS exs2d::common::cell)
exs2d_cc_test(AREA common NAME safety_envelope
  SRCS test/safety_envelope_test.cc
  DEPS exs2d::common::cell)
exs2d_cc_test(AREA common NAME cell_model
  SRCS test/cell_model_test.cc
  DEPS exs2d::common::cell_model)
exs2d_cc_test(AREA common NAME camera_driver_config
  SRCS test/camera_driver_config_test.cc
  DEPS exs2d::common::cell)
exs2d_cc_test(AREA common NAME scene_obstacles
  SRCS test/scene_obstacles_test.cc
  DEPS exs2d::common::cell_model)
