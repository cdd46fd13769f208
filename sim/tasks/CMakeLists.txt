# Simulated benchmark task families (docs/architecture.md §5): pure C++ scene, instruction, subtask DAG and reward
# generation; the sim backend instantiates the scenes in MuJoCo.
exs2d_cc_library(AREA sim NAME tasks
  SRCS
    assemble_kit.cc
    blocks_in_bowls.cc
    carry_tray_to_stand.cc
    episode.cc
    episode_evaluator.cc
    family_helpers.cc
    fold_cloth.cc
    footprint_sampler.cc
    kit_shape_table.cc
    letter_table.cc
    object_factory.cc
    oracle.cc
    palette.cc
    roll_in_bowl_then_lid.cc
    scene_text.cc
    seeded_random.cc
    stack_blocks_in_zone.cc
    stroke_geometry.cc
    symmetric_letters.cc
    task_family.cc
    task_registry.cc
  HDRS
    assemble_kit.h
    blocks_in_bowls.h
    carry_tray_to_stand.h
    episode.h
    episode_evaluator.h
    family_helpers.h
    fold_cloth.h
    footprint_sampler.h
    kit_shape_table.h
    letter_table.h
    object_factory.h
    oracle.h
    palette.h
    roll_in_bowl_then_lid.h
    scene_text.h
    seeded_random.h
    stack_blocks_in_zone.h
    stroke_geometry.h
    symmetric_letters.h
    task_family.h
    task_registry.h
  PUBLIC_DEPS
    exs2d::common::angles
    exs2d::common::domain
    absl::status
    absl::statusor
    absl::strings
    absl::str_format
    Eigen3::Eigen
  PRIVATE_DEPS
    exs2d::common::status)

exs2d_cc_test(AREA sim NAME tasks_stroke_tables SRCS test/stroke_tables_test.cc
  DEPS exs2d::sim::tasks)
exs2d_cc_test(AREA sim NAME tasks_families SRCS test/task_families_test.cc
  DEPS exs2d::sim::tasks exs2d::common::domain)
exs2d_cc_test(AREA sim NAME tasks_evaluator SRCS test/episode_evaluator_test.cc
  DEPS exs2d::sim::tasks)

exs2d_cc_benchmark(AREA sim NAME tasks_generate SRCS test/generate_benchmark.cc
  DEPS exs2d::sim::tasks)
