# Build helpers. Every project target is named exs2d_<area>_<name> and has the alias exs2d::<area>::<name>.
#
#   exs2d_cc_library(AREA common NAME status SRCS a.cc HDRS a.h PUBLIC_DEPS x PRIVATE_DEPS y)
#   exs2d_cc_binary(NAME orchestrator SRCS main.cc DEPS ...)           -> executable exs2d_<name>
#   exs2d_cc_test(AREA common NAME status SRCS test/a_test.cc DEPS ...) -> gtest binary registered with ctest
#   exs2d_cc_benchmark(AREA common NAME status SRCS bench.cc DEPS ...)  -> Google Benchmark binary
#   exs2d_proto_library(AREA proto NAME arm_v1 PROTOS a.proto GRPC DEPS exs2d::proto::common_v1)
#
# Project code compiles with warnings as errors; third-party and generated code does not.

set(EXS2D_WARNING_FLAGS -Wall -Wextra -Wpedantic -Werror -Wno-deprecated-declarations)

function(_exs2d_apply_project_flags target)
  target_compile_options(${target} PRIVATE ${EXS2D_WARNING_FLAGS})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

function(exs2d_cc_library)
  cmake_parse_arguments(ARG "HEADER_ONLY" "AREA;NAME" "SRCS;HDRS;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target exs2d_${ARG_AREA}_${ARG_NAME})
  if(ARG_SRCS)
    add_library(${target} STATIC ${ARG_SRCS} ${ARG_HDRS})
    _exs2d_apply_project_flags(${target})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  else()
    add_library(${target} INTERFACE ${ARG_HDRS})
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
  add_library(exs2d::${ARG_AREA}::${ARG_NAME} ALIAS ${target})
endfunction()

function(exs2d_cc_binary)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  set(target exs2d_${ARG_NAME})
  add_executable(${target} ${ARG_SRCS})
  _exs2d_apply_project_flags(${target})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# LABELS: ctest labels (unit is the default; contract, integration, slow are used by tests/).
# ENVIRONMENT: extra environment for the test. TIMEOUT: seconds (default 120).
function(exs2d_cc_test)
  cmake_parse_arguments(ARG "" "AREA;NAME;TIMEOUT" "SRCS;DEPS;LABELS;ENVIRONMENT;ARGS" ${ARGN})
  if(NOT EXS2D_BUILD_TESTS)
    return()
  endif()
  set(target exs2d_${ARG_AREA}_${ARG_NAME}_test)
  add_executable(${target} ${ARG_SRCS})
  _exs2d_apply_project_flags(${target})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gmock GTest::gtest_main)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_test(NAME ${ARG_AREA}.${ARG_NAME} COMMAND ${target} ${ARG_ARGS} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${ARG_AREA}.${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR};${ARG_ENVIRONMENT}")
endfunction()

function(exs2d_cc_benchmark)
  cmake_parse_arguments(ARG "" "AREA;NAME" "SRCS;DEPS" ${ARGN})
  if(NOT EXS2D_BUILD_BENCHMARKS)
    return()
  endif()
  set(target exs2d_${ARG_AREA}_${ARG_NAME}_benchmark)
  add_executable(${target} ${ARG_SRCS})
  _exs2d_apply_project_flags(${target})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

# One generated library per proto package. PROTOS are paths relative to proto/ (the import root), so that
# includes mirror the package: exs2d/arm/v1/arm_gateway.proto -> #include "exs2d/arm/v1/arm_gateway.pb.h".
# IMPORT_DIRS adds further import roots (the grpc-proto package for health and reflection).
function(exs2d_proto_library)
  cmake_parse_arguments(ARG "GRPC" "AREA;NAME;ROOT" "PROTOS;DEPS;IMPORT_DIRS" ${ARGN})
  if(NOT ARG_ROOT)
    set(ARG_ROOT ${PROJECT_SOURCE_DIR}/proto)
  endif()
  set(out_dir ${PROJECT_BINARY_DIR}/gen)
  file(MAKE_DIRECTORY ${out_dir})
  set(include_flags -I${PROJECT_SOURCE_DIR}/proto)
  foreach(dir IN LISTS ARG_IMPORT_DIRS)
    list(APPEND include_flags -I${dir})
  endforeach()
  list(APPEND include_flags -I${Protobuf_INCLUDE_DIRS})
  set(generated)
  foreach(proto IN LISTS ARG_PROTOS)
    string(REGEX REPLACE "\\.proto$" "" stem ${proto})
    set(outs ${out_dir}/${stem}.pb.cc ${out_dir}/${stem}.pb.h)
    set(plugin_flags)
    if(ARG_GRPC)
      list(APPEND outs ${out_dir}/${stem}.grpc.pb.cc ${out_dir}/${stem}.grpc.pb.h)
      set(plugin_flags --grpc_out=${out_dir} --plugin=protoc-gen-grpc=${EXS2D_GRPC_CPP_PLUGIN})
    endif()
    add_custom_command(
      OUTPUT ${outs}
      COMMAND ${EXS2D_PROTOC} ${include_flags} --cpp_out=${out_dir} ${plugin_flags} ${ARG_ROOT}/${proto}
      DEPENDS ${ARG_ROOT}/${proto} protobuf::protoc gRPC::grpc_cpp_plugin
      COMMENT "protoc ${proto}"
      VERBATIM)
    list(APPEND generated ${outs})
  endforeach()
  set(target exs2d_${ARG_AREA}_${ARG_NAME})
  add_library(${target} STATIC ${generated})
  target_include_directories(${target} SYSTEM PUBLIC ${out_dir})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++ ${ARG_DEPS})
  add_library(exs2d::${ARG_AREA}::${ARG_NAME} ALIAS ${target})
endfunction()
