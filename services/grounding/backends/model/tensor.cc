#include "services/grounding/backends/model/tensor.h"

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace exs2d::grounding {

int64_t Tensor::size() const {
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0 || __builtin_mul_overflow(n, d, &n)) return -1;
  }
  return n;
}

std::string Tensor::ShapeString() const { return absl::StrCat("[", absl::StrJoin(shape, ", "), "]"); }

absl::Status CheckShape(const Tensor& tensor, const std::vector<int64_t>& expected, absl::string_view model) {
  bool ok = tensor.shape.size() == expected.size();
  for (size_t i = 0; ok && i < expected.size(); ++i) ok = expected[i] < 0 || expected[i] == tensor.shape[i];
  for (int64_t d : tensor.shape) ok = ok && d >= 0;
  if (!ok || static_cast<int64_t>(tensor.values.size()) != tensor.size()) {
    std::vector<std::string> dims;
    for (int64_t d : expected) dims.push_back(d < 0 ? "?" : std::to_string(d));
    return absl::InternalError(absl::StrCat("model ", model, " broke its tensor contract: output ", tensor.name,
                                            " has shape ", tensor.ShapeString(), " and ", tensor.values.size(),
                                            " values, expected [", absl::StrJoin(dims, ", "), "]"));
  }
  return absl::OkStatus();
}

absl::StatusOr<const Tensor*> FindTensor(const std::vector<Tensor>& outputs, absl::string_view name,
                                         absl::string_view model) {
  for (const Tensor& t : outputs) {
    if (t.name == name) return &t;
  }
  return absl::InternalError(absl::StrCat("model ", model, " broke its tensor contract: no output ", name));
}

}  // namespace exs2d::grounding
