# Model grounding backend: OWL-ViT + SAM + CLIPort behind tensor contracts, run in process (OpenCV DNN) or on
# a KServe v2 / Triton server (gRPC, the protocol subset in proto/inference/).
exs2d_proto_library(AREA grounding NAME kserve_proto
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}/proto
  PROTOS inference/grpc_service.proto
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/proto
  GRPC)

exs2d_cc_library(AREA grounding NAME model
  SRCS tensor.cc opencv_dnn_runtime.cc kserve_runtime.cc query_embeddings.cc square_letterbox.cc
       owlvit_detector.cc sam_segmenter.cc cliport_affordance.cc model_grounder.cc
  HDRS model_config.h model_contracts.h tensor.h inference_runtime.h opencv_dnn_runtime.h kserve_runtime.h
       query_embeddings.h square_letterbox.h owlvit_detector.h sam_segmenter.h cliport_affordance.h
       model_grounder.h
  PUBLIC_DEPS exs2d::grounding::api exs2d::grounding::perception exs2d::grounding::kserve_proto ${OpenCV_LIBS}
    gRPC::grpc++ absl::synchronization absl::time
  PRIVATE_DEPS exs2d::grounding::shape_library exs2d::common::grpc_status exs2d::common::status
    nlohmann_json::nlohmann_json absl::strings absl::str_format)

if(EXS2D_BUILD_TESTS)
  # Test-only: a fake KServe v2 server (real wire protocol) that runs the tiny test models and records requests.
  exs2d_cc_library(AREA grounding NAME fake_kserve
    SRCS test/fake_kserve_server.cc test/test_models.cc
    HDRS test/fake_kserve_server.h test/test_models.h
    PUBLIC_DEPS exs2d::grounding::model exs2d::grounding::kserve_proto gRPC::grpc++ absl::synchronization
    PRIVATE_DEPS absl::strings)
endif()

exs2d_cc_test(AREA grounding NAME model
  SRCS test/model_runtime_test.cc test/model_decoding_test.cc
  DEPS exs2d::grounding::model exs2d::grounding::fake_kserve exs2d::grounding::synthetic_scene)
