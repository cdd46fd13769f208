# Test-only helpers shared by the grounding tests and the accuracy bench (the synthetic RGB-D renderer and
# scene builder), the backend conformance suite and the service test.
exs2d_cc_library(AREA grounding NAME synthetic_scene
  SRCS synthetic_renderer.cc synthetic_scene.cc
  HDRS synthetic_renderer.h synthetic_scene.h
  PUBLIC_DEPS exs2d::grounding::perception exs2d::grounding::shape_library exs2d::common::domain
  PRIVATE_DEPS absl::strings)

# Every Grounder backend against one contract (classical, learned with the committed weights, model on OpenCV
# DNN, model on KServe).
exs2d_cc_test(AREA grounding NAME conformance
  SRCS grounder_conformance_test.cc
  DEPS exs2d::grounding::classical exs2d::grounding::learned exs2d::grounding::model exs2d::grounding::fake_kserve
       exs2d::grounding::synthetic_scene
  TIMEOUT 300)

exs2d_cc_test(AREA grounding NAME service
  SRCS grounding_service_test.cc
  DEPS exs2d::grounding::service exs2d::grounding::synthetic_scene exs2d::common::observation gRPC::grpc++)

# Scenes from the arm gateway's MuJoCo simulation (the renders the system sees) and their ground-truth scorer,
# shared by the MuJoCo accuracy bench and the regression tests. Linked, never edited: the sim library belongs
# to the arm gateway.
if(TARGET exs2d::arm_gateway::sim_tasks AND TARGET exs2d::arm_gateway::sim_cell AND TARGET exs2d::arm_gateway::sim_test_util)
  exs2d_cc_library(AREA grounding NAME sim_scene
    SRCS sim_scene.cc sim_grounding_scorer.cc
    HDRS sim_scene.h sim_grounding_scorer.h
    PUBLIC_DEPS exs2d::grounding::api exs2d::grounding::perception exs2d::arm_gateway::sim
      exs2d::sim::tasks exs2d::common::domain
    PRIVATE_DEPS exs2d::arm_gateway::sim_tasks exs2d::arm_gateway::sim_cell exs2d::arm_gateway::sim_test_util
      exs2d::arm_gateway::sim_observation exs2d::common::cell
      exs2d::common::status absl::strings absl::str_format)

  exs2d_cc_test(AREA grounding NAME sim_scenes
    SRCS sim_scenes_test.cc
    DEPS exs2d::grounding::sim_scene exs2d::grounding::classical exs2d::sim::tasks exs2d::common::cell
      absl::str_format
    TIMEOUT 300)
endif()
