# Kinesthetic demonstrations on the lab cell: one arm in free-drive, pick and place recorded at key presses
# into the learned-agent dataset (common/demos). README.md.
exs2d_cc_library(AREA kinesthetic NAME recorder
  SRCS kinesthetic_recorder.cc
  HDRS kinesthetic_recorder.h
  PUBLIC_DEPS exs2d::common::demos exs2d::arm_gateway::elephant_client exs2d::arm_gateway::camera_interface
    Eigen3::Eigen absl::status absl::statusor
  PRIVATE_DEPS exs2d::common::status absl::strings)

exs2d_cc_binary(NAME kinesthetic_record
  SRCS kinesthetic_main.cc
  DEPS exs2d::kinesthetic::recorder exs2d::arm_gateway::camera exs2d::common::cell_model absl::flags
    absl::flags_parse absl::strings)

exs2d_cc_test(AREA kinesthetic NAME recorder
  SRCS test/kinesthetic_recorder_test.cc
  DEPS exs2d::kinesthetic::recorder exs2d::arm_gateway::camera exs2d::arm_gateway::elephant_fake_controller
    absl::strings)

# The recorded dataset trains the learned agent (builds where libtorch was found, as the learned backend does).
if(TARGET exs2d_grounding_learned_training AND TARGET exs2d_grounding_synthetic_scene)
  exs2d_cc_test(AREA kinesthetic NAME training
    SRCS test/kinesthetic_training_test.cc
    DEPS exs2d::kinesthetic::recorder exs2d::arm_gateway::camera exs2d::arm_gateway::elephant_fake_controller
      exs2d::grounding::learned_training exs2d::grounding::synthetic_scene absl::strings
    TIMEOUT 300)
endif()
