add_subdirectory(rules)
add_subdirectory(vlm)

# Chooses a backend by name from config.
exs2d_cc_library(AREA subtask NAME backend_factory
  SRCS backend_factory.cc
  HDRS backend_factory.h
  PUBLIC_DEPS exs2d::subtask::backend exs2d::common::backend_registry
  PRIVATE_DEPS exs2d::subtask::rules exs2d::subtask::vlm)

exs2d_cc_test(AREA subtask NAME backend_factory SRCS test/backend_factory_test.cc
  DEPS exs2d::subtask::backend_factory)
