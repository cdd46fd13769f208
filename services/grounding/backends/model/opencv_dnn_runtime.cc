#include "services/grounding/backends/model/opencv_dnn_runtime.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::grounding {

absl::StatusOr<std::unique_ptr<OpenCvDnnRuntime>> OpenCvDnnRuntime::Create(
    const std::map<std::string, std::string>& model_paths, int instances) {
  if (instances < 1) return absl::InvalidArgumentError("onnx runtime: instances must be >= 1");
  std::unique_ptr<OpenCvDnnRuntime> runtime(new OpenCvDnnRuntime());
  for (const auto& [role, path] : model_paths) {
    if (path.empty()) return absl::InvalidArgumentError(absl::StrCat("model.", role, ".onnx_path: required"));
    auto pool = std::make_unique<Pool>();
    pool->path = path;
    absl::MutexLock lock(&pool->mutex);
    for (int i = 0; i < instances; ++i) {
      try {
        auto net = std::make_unique<cv::dnn::Net>(cv::dnn::readNetFromONNX(path));
        if (net->empty()) throw cv::Exception(0, "empty network", "readNetFromONNX", __FILE__, __LINE__);
        net->setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
        net->setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
        pool->free.push_back(std::move(net));
      } catch (const cv::Exception& e) {
        return absl::InvalidArgumentError(
            absl::StrCat("model.", role, ".onnx_path: cannot load '", path, "' with OpenCV DNN: ", e.what()));
      }
    }
    runtime->pools_[role] = std::move(pool);
  }
  return runtime;
}

absl::StatusOr<std::vector<Tensor>> OpenCvDnnRuntime::Infer(absl::string_view role, const std::vector<Tensor>& inputs,
                                                            const std::vector<std::string>& outputs,
                                                            absl::Time deadline) const {
  auto it = pools_.find(role);
  if (it == pools_.end()) return absl::InvalidArgumentError(absl::StrCat("no model for role ", role));
  Pool& pool = *it->second;
  std::unique_ptr<cv::dnn::Net> net;
  {
    absl::MutexLock lock(&pool.mutex);
    auto has_free = [&pool]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(pool.mutex) { return !pool.free.empty(); };
    if (!pool.mutex.AwaitWithDeadline(absl::Condition(&has_free), deadline)) {
      return absl::DeadlineExceededError(absl::StrCat("deadline passed waiting for a free ", role, " network"));
    }
    net = std::move(pool.free.back());
    pool.free.pop_back();
  }
  std::vector<Tensor> result;
  absl::Status status;
  try {
    for (const Tensor& input : inputs) {
      std::vector<int> dims(input.shape.begin(), input.shape.end());
      // setInput copies the blob, so a header over the caller's (const) values is enough.
      cv::Mat blob(static_cast<int>(dims.size()), dims.data(), CV_32F, const_cast<float*>(input.values.data()));
      net->setInput(blob, input.name);
    }
    std::vector<cv::Mat> blobs;
    std::vector<cv::String> names(outputs.begin(), outputs.end());
    net->forward(blobs, names);
    for (size_t i = 0; i < blobs.size() && i < outputs.size(); ++i) {
      Tensor t;
      t.name = outputs[i];
      const cv::Mat blob = blobs[i].isContinuous() ? blobs[i] : blobs[i].clone();
      for (int d = 0; d < blob.dims; ++d) t.shape.push_back(blob.size[d]);
      if (blob.type() != CV_32F) {
        status = absl::InternalError(absl::StrCat("model ", role, ": output ", t.name, " is not FP32"));
        break;
      }
      const float* data = blob.ptr<float>();
      t.values.assign(data, data + blob.total());
      result.push_back(std::move(t));
    }
  } catch (const cv::Exception& e) {
    status = absl::InternalError(absl::StrCat("model ", role, " ('", pool.path, "') failed in OpenCV DNN: ", e.what()));
  }
  {
    absl::MutexLock lock(&pool.mutex);
    pool.free.push_back(std::move(net));
  }
  if (!status.ok()) return status;
  if (absl::Now() > deadline) return absl::DeadlineExceededError(absl::StrCat("deadline passed during ", role));
  return result;
}

}  // namespace exs2d::grounding
