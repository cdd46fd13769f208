exs2d_cc_library(AREA subtask NAME vlm
  SRCS chat_completion_client.cc curl_http_client.cc image_data_url.cc model_reply.cc plan_json.cc
       prompt_library.cc vlm_backend.cc
  HDRS chat_completion_client.h curl_http_client.h image_data_url.h model_reply.h plan_json.h prompt_library.h
       vlm_backend.h vlm_backend_config.h
  PUBLIC_DEPS exs2d::subtask::backend nlohmann_json::nlohmann_json absl::status absl::statusor absl::strings
              absl::time
  PRIVATE_DEPS exs2d::subtask::plan exs2d::common::status CURL::libcurl spdlog::spdlog ${OpenCV_LIBS})

if(EXS2D_BUILD_TESTS OR EXS2D_BUILD_BENCHMARKS)
  # Test-only OpenAI-compatible server on loopback (POSIX sockets), shared by the tests and the benchmark.
  exs2d_cc_library(AREA subtask NAME fake_openai_server
    SRCS test/fake_openai_server.cc
    HDRS test/fake_openai_server.h
    PUBLIC_DEPS absl::status absl::statusor absl::strings absl::synchronization Threads::Threads
    PRIVATE_DEPS nlohmann_json::nlohmann_json)
endif()

exs2d_cc_test(AREA subtask NAME vlm_backend
  SRCS test/model_reply_test.cc test/vlm_backend_test.cc
  DEPS exs2d::subtask::vlm exs2d::subtask::fake_openai_server exs2d::subtask::rules exs2d::subtask::plan
       exs2d::common::image nlohmann_json::nlohmann_json ${OpenCV_LIBS})

exs2d_cc_benchmark(AREA subtask NAME vlm_overhead
  SRCS test/vlm_overhead_benchmark.cc
  DEPS exs2d::subtask::vlm exs2d::subtask::fake_openai_server exs2d::common::image nlohmann_json::nlohmann_json
       ${OpenCV_LIBS})
