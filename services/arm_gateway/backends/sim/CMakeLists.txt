# MuJoCo simulation backend of the arm gateway: physics worlds built from the cell config and URDFs,
# trajectory execution with suction, OSMesa RGB-D rendering, many worlds per process.

# Debian's libmujoco-dev 2.2.2 exports /usr/include/libqhull_r/ as an include directory of mujoco::mujoco
# although that directory only exists with libqhull-dev; CMake refuses non-existent interface include
# paths. MuJoCo's public headers do not include qhull, so drop the missing entries.
if(TARGET mujoco::mujoco)
  get_target_property(_exs2d_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  if(_exs2d_mujoco_includes)
    set(_exs2d_mujoco_existing)
    foreach(dir IN LISTS _exs2d_mujoco_includes)
      if(EXISTS "${dir}")
        list(APPEND _exs2d_mujoco_existing "${dir}")
      endif()
    endforeach()
    set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_exs2d_mujoco_existing}")
  endif()
endif()
exs2d_cc_library(AREA arm_gateway NAME sim
  SRCS
    mjcf_builder.cc
    mujoco_model.cc
    sim_renderer.cc
    sim_renderer_pool.cc
    sim_world.cc
    sim_world_registry.cc
    urdf_chain.cc
  HDRS
    mjcf_builder.h
    mujoco_model.h
    sim_renderer.h
    sim_renderer_pool.h
    sim_types.h
    sim_world.h
    sim_world_registry.h
    urdf_chain.h
  PUBLIC_DEPS
    exs2d::common::camera_intrinsics
    Eigen3::Eigen
    mujoco::mujoco
    absl::status
    absl::statusor
    absl::strings
    absl::synchronization
  PRIVATE_DEPS
    exs2d::common::status
    PkgConfig::OSMESA
    urdfdom::urdfdom_model
    absl::str_format
    spdlog::spdlog)

# The bridge to the benchmark task families is its own library so that the simulator core does not depend
# on them.
exs2d_cc_library(AREA arm_gateway NAME sim_tasks
  SRCS sim_task_episode.cc
  HDRS sim_task_episode.h
  PUBLIC_DEPS exs2d::arm_gateway::sim exs2d::sim::tasks
  PRIVATE_DEPS exs2d::common::status)

# A rendered frame as the one in-memory observation type (header only).
exs2d_cc_library(AREA arm_gateway NAME sim_observation
  HDRS frame_observation.h
  PUBLIC_DEPS exs2d::arm_gateway::sim exs2d::common::rgbd_observation opencv_core absl::time)

exs2d_cc_library(AREA arm_gateway NAME sim_cell
  SRCS sim_cell_config.cc
  HDRS sim_cell_config.h
  PUBLIC_DEPS exs2d::arm_gateway::sim exs2d::common::cell)

exs2d_cc_library(AREA arm_gateway NAME sim_test_util
  SRCS test/sim_test_util.cc
  HDRS test/sim_test_util.h
  PUBLIC_DEPS exs2d::arm_gateway::sim
  PRIVATE_DEPS exs2d::arm_gateway::sim_cell exs2d::common::cell exs2d::common::status exs2d::common::robot
    absl::str_format)

exs2d_cc_test(AREA arm_gateway NAME sim_builder
  SRCS test/mjcf_builder_test.cc
  DEPS exs2d::arm_gateway::sim exs2d::arm_gateway::sim_test_util)
exs2d_cc_test(AREA arm_gateway NAME sim_world
  SRCS test/sim_world_test.cc
  DEPS exs2d::arm_gateway::sim exs2d::arm_gateway::sim_test_util)
exs2d_cc_test(AREA arm_gateway NAME sim_cloth_probe
  SRCS test/cloth_probe_test.cc
  DEPS exs2d::arm_gateway::sim)
exs2d_cc_test(AREA arm_gateway NAME sim_render
  SRCS test/sim_render_test.cc
  DEPS exs2d::arm_gateway::sim exs2d::arm_gateway::sim_test_util)
exs2d_cc_test(AREA arm_gateway NAME sim_renderer_pool
  SRCS test/sim_renderer_pool_test.cc
  DEPS exs2d::arm_gateway::sim exs2d::arm_gateway::sim_test_util)

exs2d_cc_test(AREA arm_gateway NAME sim_cell_config
  SRCS test/sim_cell_config_test.cc
  DEPS exs2d::arm_gateway::sim_cell exs2d::arm_gateway::sim_test_util exs2d::sim::tasks)

# Seed 1 of every family and split (fold-cloth's two add ~15 s; 300 s ran out on a loaded 2-core machine).
exs2d_cc_test(AREA arm_gateway NAME sim_tasks
  SRCS test/sim_task_episode_test.cc
  DEPS exs2d::arm_gateway::sim_tasks exs2d::arm_gateway::sim_test_util
  TIMEOUT 450)
# Issue 3's oracle replay at full size: 20 seeds per family and split, one ctest entry per family (about
# 2-5 min each on a loaded machine; label "slow": `ctest -L slow`, or `-LE slow` to skip them).
if(TARGET exs2d_arm_gateway_sim_tasks_test)
  foreach(family stack_blocks_in_zone blocks_in_bowls symmetric_letters assemble_kit roll_in_bowl_then_lid carry_tray_to_stand
          fold_cloth)
    add_test(NAME arm_gateway.sim_oracle_replay_${family}
      COMMAND exs2d_arm_gateway_sim_tasks_test --gtest_filter=Families/OracleReplayTest.*/${family}_*
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(arm_gateway.sim_oracle_replay_${family} PROPERTIES LABELS "slow" TIMEOUT 900
      ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_ORACLE_SEEDS=20")
  endforeach()
endif()

exs2d_cc_benchmark(AREA arm_gateway NAME sim
  SRCS test/sim_benchmark.cc
  DEPS exs2d::arm_gateway::sim_tasks exs2d::arm_gateway::sim_test_util)

