# Classical grounding backend (embedded default): OpenCV geometry and colour on the heightmap.
exs2d_cc_library(AREA grounding NAME shape_library
  SRCS shape_library.cc shape_region.cc
  HDRS shape_library.h shape_region.h
  PUBLIC_DEPS absl::strings)

exs2d_cc_library(AREA grounding NAME classical
  SRCS shape_matcher.cc scene_parser.cc scene_cache.cc gripper_grasp.cc classical_grounder.cc
  HDRS classical_config.h shape_matcher.h scene_parser.h scene_cache.h gripper_grasp.h classical_grounder.h
  PUBLIC_DEPS exs2d::grounding::api exs2d::grounding::perception exs2d::grounding::shape_library
    absl::synchronization
  PRIVATE_DEPS exs2d::common::status absl::hash absl::str_format absl::strings)

exs2d_cc_test(AREA grounding NAME classical
  SRCS test/classical_grounder_test.cc
  DEPS exs2d::grounding::classical exs2d::grounding::synthetic_scene)

exs2d_cc_test(AREA grounding NAME gripper_grasp
  SRCS test/gripper_grasp_test.cc
  DEPS exs2d::grounding::classical)

# Stroke tables against the task families' own (links the tasks library in this test only).
exs2d_cc_test(AREA grounding NAME shape_library_drift
  SRCS test/shape_library_drift_test.cc
  DEPS exs2d::grounding::shape_library exs2d::sim::tasks)

exs2d_cc_test(AREA grounding NAME scene_cache
  SRCS test/scene_cache_test.cc
  DEPS exs2d::grounding::classical absl::synchronization)

exs2d_cc_test(AREA grounding NAME shape_region
  SRCS test/shape_region_test.cc
  DEPS exs2d::grounding::shape_library)
