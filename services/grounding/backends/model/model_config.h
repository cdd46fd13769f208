// Configuration of the model grounding backend (OWL-ViT + SAM + CLIPort, docs/architecture.md §1 step 2). The tensor
// contracts these models must honour are in model_contracts.h; README.md says how to export and serve them.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_CONFIG_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "services/grounding/perception/heightmap.h"
#include "services/grounding/perception/model_input_adapter.h"

namespace exs2d::grounding {

// Where one model comes from: an ONNX file (runtime "onnx") or a model name on the KServe server.
struct ModelLocation {
  std::string onnx_path;     // Runtime onnx.
  std::string served_name;   // Runtime kserve.
};

struct ModelBackendConfig {
  std::string runtime = "onnx";  // "onnx": in-process OpenCV DNN. "kserve": remote KServe v2 / Triton (gRPC).
  ModelLocation detector{"", "owlvit"};
  ModelLocation segmenter{"", "sam"};
  ModelLocation pick{"", "cliport_pick"};
  ModelLocation place{"", "cliport_place"};

  // onnx: cv::dnn::Net copies per model (a Net runs one forward at a time; calls beyond this wait).
  int onnx_instances = 2;
  // kserve: server address, model version ("" = the server's choice), per-call timeout and how long start-up
  // waits for ServerReady + ModelReady of every model.
  std::string kserve_target;
  std::string kserve_model_version;
  double kserve_timeout_s = 10.0;
  double ready_timeout_s = 60.0;

  // Contract sizes (model_contracts.h).
  int detector_input_size = 768;
  int segmenter_input_size = 1024;
  int rotations = 36;
  ModelInputSpec cliport;  // 320 x 160 at the Ravens pixel size, centred on the workspace.

  // OWL-ViT text side: query text -> embedding, exported offline from the text tower (JSON, README.md).
  std::string query_embeddings_path;
  double detection_threshold = 0.1;  // On sigmoid scores.
  double nms_iou = 0.3;
  // DescribeScene asks the detector for these queries (one object per query and detection).
  std::vector<std::string> describe_queries;

  double pixel_size_m = kRavensPixelSizeM;  // Heightmap grid of every request.
  int64_t max_grid_pixels = int64_t{1024} * 1024;
  HeightmapOptions heightmap;
  double fixed_mask_size_m = 0.08;   // MaskMode::kFixed square side.
  double refine_crop_size_m = 0.12;  // Refinement: SAM is re-prompted with a box this size around each estimate.
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_CONFIG_H_
