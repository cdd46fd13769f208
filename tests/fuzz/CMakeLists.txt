# libFuzzer targets for the parsers of untrusted input (issue 17 point 7). Seeds: corpus/<name>/; inputs that
# once crashed a target: regressions/<name>/.
#   ordinary build: exs2d_fuzz_<name>_replay_test (ctest fuzz.<name>_replay, label unit) runs every seed and
#                   regression input through the target, so both stay green in CI;
#   -DEXS2D_FUZZ=ON (clang, tools/fuzz.sh): exs2d_fuzz_<name> is the libFuzzer binary.
function(exs2d_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  if(EXS2D_FUZZ)
    exs2d_cc_binary(NAME fuzz_${name} SRCS ${ARG_SRCS} DEPS ${ARG_DEPS})
    target_link_options(exs2d_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    exs2d_cc_test(AREA fuzz NAME ${name}_replay
      SRCS ${ARG_SRCS} corpus_replay_test.cc
      DEPS ${ARG_DEPS}
      ENVIRONMENT "EXS2D_FUZZ_CORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  endif()
endfunction()

exs2d_fuzz_target(request_validator SRCS request_validator_fuzz.cc
  DEPS exs2d::common::validation exs2d::proto::orchestrator_v1 exs2d::proto::subtask_v1)
exs2d_fuzz_target(pro630_reply_reader SRCS pro630_reply_reader_fuzz.cc
  DEPS exs2d::arm_gateway::elephant_protocol)
exs2d_fuzz_target(model_reply SRCS model_reply_fuzz.cc DEPS exs2d::subtask::vlm)
exs2d_fuzz_target(image_decode SRCS image_decode_fuzz.cc DEPS exs2d::common::image)
exs2d_fuzz_target(observation_decode SRCS observation_decode_fuzz.cc DEPS exs2d::common::observation)
exs2d_fuzz_target(instruction_parser SRCS instruction_parser_fuzz.cc DEPS exs2d::subtask::rules)
exs2d_fuzz_target(config_yaml SRCS config_yaml_fuzz.cc DEPS exs2d::common::config)
exs2d_fuzz_target(kserve_response SRCS kserve_response_fuzz.cc DEPS exs2d::grounding::model)
