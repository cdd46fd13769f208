# Evaluation of subtask backends: the token-accuracy metric and the bench command over the simulated task
# families.
exs2d_cc_library(AREA subtask NAME token_accuracy
  SRCS paraphraser.cc token_accuracy.cc
  HDRS paraphraser.h token_accuracy.h
  PUBLIC_DEPS exs2d::common::domain
  PRIVATE_DEPS absl::strings)

exs2d_cc_test(AREA subtask NAME token_accuracy SRCS test/token_accuracy_test.cc test/paraphraser_test.cc
  DEPS exs2d::subtask::token_accuracy)

# The ground truth comes from the arm gateway's task families; without them the bench is not built.
exs2d_cc_binary(NAME subtask_token_accuracy_bench
  SRCS token_accuracy_bench.cc
  DEPS exs2d::subtask::token_accuracy exs2d::subtask::backend_factory exs2d::sim::tasks
       nlohmann_json::nlohmann_json absl::strings absl::time)
# The figure the issue asks for, as a test: rules token accuracy over 400 evaluation episodes.
exs2d_cc_test(AREA subtask NAME rules_token_accuracy
  SRCS test/rules_token_accuracy_test.cc
  DEPS exs2d::subtask::token_accuracy exs2d::subtask::backend_factory exs2d::sim::tasks)

# The phrasing evaluation set (issue 20 point 2): JSON lines under phrasings/, scenes from sim/tasks.
exs2d_cc_library(AREA subtask NAME phrasing_set
  SRCS phrasing_set.cc
  HDRS phrasing_set.h
  PUBLIC_DEPS exs2d::subtask::backend exs2d::common::domain absl::status absl::statusor
  PRIVATE_DEPS exs2d::subtask::token_accuracy exs2d::sim::tasks exs2d::common::status nlohmann_json::nlohmann_json
               absl::strings absl::time)

exs2d_cc_binary(NAME subtask_phrasing_eval
  SRCS phrasing_eval.cc
  DEPS exs2d::subtask::phrasing_set exs2d::subtask::backend_factory nlohmann_json::nlohmann_json absl::strings)

exs2d_cc_test(AREA subtask NAME phrasing_set
  SRCS test/phrasing_set_test.cc
  DEPS exs2d::subtask::phrasing_set exs2d::subtask::backend_factory)
