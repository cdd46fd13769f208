// In-process inference: ONNX files loaded with cv::dnn::readNetFromONNX and run on OpenCV's CPU backend.
//
// A cv::dnn::Net is not safe for concurrent forward passes, so each model keeps `instances` independent
// copies; a call takes a free copy (waiting for one while all are busy), so at most `instances` calls of one
// model run at once.
//
// Thread-safety: Infer is safe concurrently. Status codes: see inference_runtime.h; Create returns
// INVALID_ARGUMENT naming the role and file for a missing or unreadable model.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_OPENCV_DNN_RUNTIME_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_OPENCV_DNN_RUNTIME_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/grounding/backends/model/inference_runtime.h"

namespace exs2d::grounding {

class OpenCvDnnRuntime final : public InferenceRuntime {
 public:
  // `model_paths`: role -> ONNX file.
  static absl::StatusOr<std::unique_ptr<OpenCvDnnRuntime>> Create(const std::map<std::string, std::string>& model_paths,
                                                                  int instances);

  absl::string_view runtime_name() const override { return "onnx"; }
  absl::StatusOr<std::vector<Tensor>> Infer(absl::string_view role, const std::vector<Tensor>& inputs,
                                            const std::vector<std::string>& outputs,
                                            absl::Time deadline) const override;

 private:
  struct Pool {
    std::string path;
    mutable absl::Mutex mutex;
    std::vector<std::unique_ptr<cv::dnn::Net>> free ABSL_GUARDED_BY(mutex);
  };

  OpenCvDnnRuntime() = default;

  std::map<std::string, std::unique_ptr<Pool>, std::less<>> pools_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_OPENCV_DNN_RUNTIME_H_
