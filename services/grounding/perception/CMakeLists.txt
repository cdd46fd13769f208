exs2d_cc_library(AREA grounding NAME perception
  SRCS observation.cc heightmap_geometry.cc heightmap.cc model_input_adapter.cc color_palette.cc masks.cc
       container_opening.cc
  HDRS observation.h heightmap_geometry.h heightmap.h model_input_adapter.h color_palette.h masks.h
       container_opening.h
  PUBLIC_DEPS exs2d::common::camera_intrinsics exs2d::common::observation exs2d::common::domain absl::status absl::statusor absl::strings absl::time Eigen3::Eigen
    ${OpenCV_LIBS}
  PRIVATE_DEPS exs2d::common::status absl::flat_hash_set)

exs2d_cc_test(AREA grounding NAME perception
  SRCS test/heightmap_test.cc test/heightmap_geometry_test.cc test/model_input_adapter_test.cc
       test/color_palette_test.cc test/masks_test.cc test/observation_test.cc
       test/container_opening_test.cc
  DEPS exs2d::grounding::perception exs2d::grounding::synthetic_scene)
