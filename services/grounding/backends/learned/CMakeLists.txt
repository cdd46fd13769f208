# Learned grounding backend: the single-arm agent trained here from single-arm demonstrations (libtorch,
# CPU), served in process; and its training command. README.md has the design, the commands and the figures.
exs2d_cc_library(AREA grounding NAME learned
  SRCS grounding_network.cc subtask_vocabulary.cc network_input.cc model_file.cc learned_grounder.cc
  HDRS grounding_network.h subtask_vocabulary.h network_input.h model_file.h learned_config.h learned_grounder.h
  PUBLIC_DEPS exs2d::grounding::api exs2d::grounding::classical exs2d::common::domain exs2d::third_party::torch
    nlohmann_json::nlohmann_json absl::statusor
  PRIVATE_DEPS exs2d::common::status absl::strings absl::str_format ${OpenCV_LIBS})

exs2d_cc_library(AREA grounding NAME learned_training
  SRCS training/training_set.cc training/trainer.cc
  HDRS training/training_set.h training/trainer.h
  PUBLIC_DEPS exs2d::grounding::learned exs2d::common::demos
  PRIVATE_DEPS exs2d::common::status absl::strings absl::str_format ${OpenCV_LIBS})

exs2d_cc_binary(NAME train_grounding
  SRCS training/train_main.cc
  DEPS exs2d::grounding::learned_training absl::flags absl::flags_parse absl::strings)

exs2d_cc_test(AREA grounding NAME learned
  SRCS test/network_input_test.cc test/subtask_vocabulary_test.cc test/model_file_test.cc
    test/grounding_network_test.cc
  DEPS exs2d::grounding::learned exs2d::grounding::synthetic_scene)
exs2d_cc_test(AREA grounding NAME learned_training
  SRCS test/training_test.cc
  DEPS exs2d::grounding::learned_training exs2d::grounding::synthetic_scene exs2d::common::status TIMEOUT 300)
exs2d_cc_test(AREA grounding NAME learned_committed_weights
  SRCS test/committed_weights_test.cc
  DEPS exs2d::grounding::learned exs2d::common::demos absl::strings TIMEOUT 300)
exs2d_cc_test(AREA grounding NAME learned_grounder
  SRCS test/learned_grounder_test.cc
  DEPS exs2d::grounding::learned exs2d::common::demos TIMEOUT 120)
