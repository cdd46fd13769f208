exs2d_cc_library(AREA coordinator NAME motion
  SRCS trajectory.cc planner_registry.cc path_validation.cc joint_space_planner.cc cartesian_path.cc round_planner.cc
    round_request_pruning.cc
    relay_point.cc reach_bound.cc pipelined_places.cc group_motion_failure.cc motion_failure.cc
    action_kinematics.cc relay_leg.cc reach_table.cc pair_sequencer.cc candidate_loop.cc joint_carry.cc
    motion_builder.cc
  HDRS trajectory.h planner_registry.h path_validation.h joint_space_planner.h cartesian_path.h round_planner.h
    relay_point.h reach_bound.h ik_acceptor.h pipelined_places.h group_motion_failure.h round_request_pruning.h
    motion_failure.h action_kinematics.h relay_leg.h reach_table.h pair_sequencer.h candidate_loop.h joint_carry.h
    motion_builder.h
  PUBLIC_DEPS exs2d::coordinator::scheduling exs2d::common::cell_model exs2d::common::robot exs2d::common::domain
    exs2d::third_party::ompl absl::status absl::statusor absl::strings Eigen3::Eigen
  PRIVATE_DEPS absl::str_format)


exs2d_cc_test(AREA coordinator NAME motion SRCS test/round_planner_test.cc
  DEPS exs2d::coordinator::motion TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME motion_relay SRCS test/relay_round_test.cc
  DEPS exs2d::coordinator::motion TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME pipelined_places SRCS test/pipelined_places_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_simultaneous SRCS test/simultaneous_round_test.cc
  DEPS exs2d::coordinator::motion TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME motion_pick_descent SRCS test/pick_descent_test.cc
  DEPS exs2d::coordinator::motion TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME round_request_pruning SRCS test/round_request_pruning_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME reach_bound SRCS test/reach_bound_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_failure SRCS test/motion_failure_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_gripper SRCS test/gripper_round_test.cc
  DEPS exs2d::coordinator::motion)

# First-round requests from the benchmark task families' scene generators (the pure C++ simulation
# library sim/tasks, no MuJoCo), for the motion benchmark and the family-scene test.
exs2d_cc_library(AREA coordinator NAME motion_family_scenes
  SRCS testing/family_scenes.cc
  HDRS testing/family_scenes.h
  PUBLIC_DEPS exs2d::coordinator::motion exs2d::sim::tasks absl::statusor
  PRIVATE_DEPS exs2d::coordinator::service exs2d::coordinator::scheduling exs2d::common::domain_proto
    exs2d::common::geometry absl::strings)
exs2d_cc_test(AREA coordinator NAME motion_family_scenes SRCS test/family_scenes_test.cc
  DEPS exs2d::coordinator::motion_family_scenes TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME motion_relay_family_scenes SRCS test/relay_family_scenes_test.cc
  DEPS exs2d::coordinator::motion_family_scenes TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME motion_pair_sequencing SRCS test/pair_sequencing_family_test.cc
  DEPS exs2d::coordinator::motion_family_scenes TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME motion_parked_arm SRCS test/parked_arm_family_test.cc
  DEPS exs2d::coordinator::motion_family_scenes TIMEOUT 300)
exs2d_cc_benchmark(AREA coordinator NAME motion SRCS benchmark/motion_benchmark.cc
  DEPS exs2d::coordinator::motion exs2d::coordinator::motion_family_scenes nlohmann_json::nlohmann_json)
if(TARGET exs2d_coordinator_motion_benchmark)
  target_compile_definitions(exs2d_coordinator_motion_benchmark PRIVATE EXS2D_HAVE_FAMILY_SCENES=1)
endif()
exs2d_cc_test(AREA coordinator NAME motion_gripper_family_scenes SRCS test/gripper_family_scenes_test.cc
  DEPS exs2d::coordinator::motion_family_scenes TIMEOUT 300)
exs2d_cc_test(AREA coordinator NAME motion_reach_table SRCS test/reach_table_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_pair_sequencer SRCS test/pair_sequencer_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_candidate_loop SRCS test/candidate_loop_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_builder SRCS test/motion_builder_test.cc
  DEPS exs2d::coordinator::motion)
exs2d_cc_test(AREA coordinator NAME motion_joint_carry SRCS test/joint_carry_test.cc
  DEPS exs2d::coordinator::motion_family_scenes TIMEOUT 300)
