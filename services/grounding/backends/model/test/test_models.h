// Test-only: builds the tiny contract models (make_test_models.py, run by /usr/bin/python3 with python3-onnx)
// into a fresh temporary directory, and the model-backend config that uses them.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TEST_TEST_MODELS_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TEST_TEST_MODELS_H_

#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "services/grounding/backends/model/model_config.h"

namespace exs2d::grounding::testing {

// Sizes and weights baked into the test models (make_test_models.py).
inline constexpr int kTestDetectorSize = 256;
inline constexpr int kTestDetectorPatch = 4;
inline constexpr int kTestSegmenterSize = 256;
inline constexpr int kTestPlaceBestBin = 3;  // K0: the place model's bias peaks at this rotation bin.

// Directory holding detector.onnx, segmenter.onnx, pick.onnx, place.onnx and query_embeddings.json; built
// once per process. INTERNAL when python3-onnx fails.
absl::StatusOr<std::string> TestModelDir();

// role -> ONNX path.
std::map<std::string, std::string> TestModelPaths(const std::string& dir);

// runtime "onnx" over the test models, describe queries for the common colours.
ModelBackendConfig TestModelConfig(const std::string& dir);

}  // namespace exs2d::grounding::testing

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TEST_TEST_MODELS_H_
