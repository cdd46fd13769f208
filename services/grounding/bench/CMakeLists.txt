# Grounding figures (latency, accuracy over the task families) as JSON; see services/grounding/README.md.
exs2d_cc_binary(NAME grounding_bench
  SRCS grounding_bench.cc
  DEPS exs2d::grounding::classical exs2d::grounding::service exs2d::grounding::synthetic_scene
       exs2d::sim::tasks exs2d::common::domain exs2d::common::domain_proto exs2d::common::observation
       gRPC::grpc++ nlohmann_json::nlohmann_json absl::strings)

# Accuracy on the arm gateway's MuJoCo renders, both splits (issue 4 point 11).
if(TARGET exs2d::grounding::sim_scene)
  exs2d_cc_binary(NAME grounding_sim_bench
    SRCS sim_grounding_bench.cc
    DEPS exs2d::grounding::classical exs2d::grounding::learned exs2d::grounding::sim_scene exs2d::sim::tasks
         exs2d::common::domain nlohmann_json::nlohmann_json absl::strings absl::str_format ${OpenCV_LIBS})
endif()
# DescribeScene latency on the MuJoCo renders, per family.
if(TARGET exs2d::grounding::sim_scene)
  exs2d_cc_binary(NAME grounding_sim_latency
    SRCS sim_latency_bench.cc
    DEPS exs2d::grounding::classical exs2d::grounding::sim_scene exs2d::sim::tasks absl::time)
endif()
# Where one GroundSubtask of the learned backend spends its time, stage by stage, on the committed eval sample.
exs2d_cc_binary(NAME grounding_learned_profile
  SRCS learned_profile_bench.cc
  DEPS exs2d::grounding::learned exs2d::common::demos nlohmann_json::nlohmann_json)
