#include "services/grounding/backends/model/test/test_models.h"

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "absl/strings/str_cat.h"

namespace exs2d::grounding::testing {

absl::StatusOr<std::string> TestModelDir() {
  static std::once_flag once;
  static absl::StatusOr<std::string>* dir = nullptr;
  std::call_once(once, [] {
    const char* tmp = std::getenv("TEST_TMPDIR");
    std::string pattern = absl::StrCat(tmp != nullptr ? tmp : "/tmp", "/exs2d_grounding_models_XXXXXX");
    if (mkdtemp(pattern.data()) == nullptr) {
      dir = new absl::StatusOr<std::string>(absl::InternalError("mkdtemp failed"));
      return;
    }
    const char* source = std::getenv("EXS2D_SOURCE_DIR");
    const std::string script = absl::StrCat(source != nullptr ? source : ".",
                                            "/services/grounding/backends/model/test/make_test_models.py");
    const std::string command = absl::StrCat("/usr/bin/python3 ", script, " ", pattern);
    if (std::system(command.c_str()) != 0) {
      dir = new absl::StatusOr<std::string>(absl::InternalError(absl::StrCat("failed: ", command)));
      return;
    }
    dir = new absl::StatusOr<std::string>(pattern);
    // The models are rebuilt by every test process; do not leave them behind.
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(**dir, ignored);
    });
  });
  return *dir;
}

std::map<std::string, std::string> TestModelPaths(const std::string& dir) {
  return {{"detector", dir + "/detector.onnx"},
          {"segmenter", dir + "/segmenter.onnx"},
          {"pick", dir + "/pick.onnx"},
          {"place", dir + "/place.onnx"}};
}

ModelBackendConfig TestModelConfig(const std::string& dir) {
  ModelBackendConfig config;
  config.runtime = "onnx";
  const auto paths = TestModelPaths(dir);
  config.detector.onnx_path = paths.at("detector");
  config.segmenter.onnx_path = paths.at("segmenter");
  config.pick.onnx_path = paths.at("pick");
  config.place.onnx_path = paths.at("place");
  config.onnx_instances = 2;
  config.detector_input_size = kTestDetectorSize;
  config.segmenter_input_size = kTestSegmenterSize;
  config.query_embeddings_path = dir + "/query_embeddings.json";
  config.detection_threshold = 0.5;
  config.describe_queries = {"red block", "blue block", "green block", "yellow block", "blue bowl",
                             "red bowl", "green zone", "yellow zone"};
  return config;
}

}  // namespace exs2d::grounding::testing
