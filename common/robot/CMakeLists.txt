# Robot kinematics (URDF model, FK, Jacobian, IK) and collision checking (FCL) shared by the coordinator's
# motion planner and the arm gateway's safety layer.
exs2d_cc_library(AREA common NAME robot
  SRCS
    arm_collision_model.cc
    cell_collision_checker.cc
    collision_types.cc
    analytic_ik.cc
    inverse_kinematics.cc
    pose_utils.cc
    robot_model.cc
    shape_distance.cc
  HDRS
    analytic_ik.h
    arm_collision_model.h
    cell_collision_checker.h
    collision_types.h
    inverse_kinematics.h
    piecewise_linear.h
    pose_utils.h
    robot_model.h
    shape_distance.h
  PUBLIC_DEPS Eigen3::Eigen absl::status absl::statusor absl::strings
  PRIVATE_DEPS exs2d::common::status fcl urdfdom::urdfdom_model)

exs2d_cc_test(AREA common NAME robot_model
  SRCS test/robot_model_test.cc
  DEPS exs2d::common::robot)
exs2d_cc_test(AREA common NAME robot_inverse_kinematics
  SRCS test/inverse_kinematics_test.cc
  DEPS exs2d::common::robot)
exs2d_cc_test(AREA common NAME robot_analytic_ik
  SRCS test/analytic_ik_test.cc
  DEPS exs2d::common::robot)
exs2d_cc_test(AREA common NAME robot_collision
  SRCS test/cell_collision_checker_test.cc
  DEPS exs2d::common::robot)

exs2d_cc_benchmark(AREA common NAME robot
  SRCS test/robot_benchmark.cc
  DEPS exs2d::common::robot)
exs2d_cc_benchmark(AREA common NAME analytic_ik
  SRCS test/analytic_ik_benchmark.cc
  DEPS exs2d::common::robot)
exs2d_cc_test(AREA common NAME robot_piecewise_linear
  SRCS test/piecewise_linear_test.cc
  DEPS exs2d::common::robot)
exs2d_cc_test(AREA common NAME robot_pose_utils
  SRCS test/pose_utils_test.cc
  DEPS exs2d::common::robot)
