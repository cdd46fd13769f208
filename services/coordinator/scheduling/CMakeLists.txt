exs2d_cc_library(AREA coordinator NAME scheduling
  SRCS schedule.cc scheduler.cc compiled_problem.cc lower_bound.cc greedy_allocator.cc optimal_allocator.cc
    grounding_candidates.cc
  HDRS schedule.h scheduler.h compiled_problem.h lower_bound.h greedy_allocator.h optimal_allocator.h
    grounding_candidates.h
  PUBLIC_DEPS exs2d::common::domain absl::status absl::statusor absl::strings Eigen3::Eigen)

exs2d_cc_test(AREA coordinator NAME scheduler SRCS test/scheduler_test.cc DEPS exs2d::coordinator::scheduling)
exs2d_cc_test(AREA coordinator NAME grounding_candidates SRCS test/grounding_candidates_test.cc
  DEPS exs2d::coordinator::scheduling)
exs2d_cc_test(AREA coordinator NAME scheduler_brute_force SRCS test/scheduler_brute_force_test.cc
  DEPS exs2d::coordinator::scheduling)

exs2d_cc_benchmark(AREA coordinator NAME scheduler SRCS benchmark/scheduler_benchmark.cc DEPS exs2d::coordinator::scheduling)
exs2d_cc_test(AREA coordinator NAME scheduler_simultaneity SRCS test/scheduler_simultaneity_test.cc
  DEPS exs2d::coordinator::scheduling)
