exs2d_cc_library(AREA coordinator NAME motion
  SRCS trajectory.cc planner_registry.cc path_validation.cc joint_space_planner.cc cartesian_path.cc round_planner.cc
  HDRS trajectory.h planner_registry.h path_validation.h joint_space_planner.h cartesian_path.h round_planner.h
  PUBLIC_DEPS exs2d::coordinator::scheduling exs2d::common::cell_model exs2d::common::robot exs2d::common::domain
    exs2d::third_party::ompl absl::status absl::statusor absl::strings Eigen3::Eigen
  PRIVATE_DEPS absl::str_format)


exs2d_cc_test(AREA coordinator NAME motion SRCS test/round_planner_test.cc
  DEPS exs2d::coordinator::motion TIMEOUT 300)

exs2d_cc_benchmark(AREA coordinator NAME motion SRCS benchmark/motion_benchmark.cc DEPS exs2d::coordinator::motion)
