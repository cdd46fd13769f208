// A dense FP32 tensor as the model runtimes exchange it (every tensor contract in model_contracts.h is FP32):
// a name, a shape (row-major, outermost first) and the values.
//
// Thread-safety: plain value.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TENSOR_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TENSOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::grounding {

struct Tensor {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> values;  // Product of shape elements.

  // Product of the shape (1 for a scalar); -1 when a dimension is negative or the product overflows int64 (a
  // shape from a model server is untrusted input), so it never equals a vector's size.
  int64_t size() const;
  std::string ShapeString() const;  // "[1, 3, 768, 768]".
};

// INTERNAL naming the model and tensor unless `tensor.shape` equals `expected` (entries < 0 match any size)
// and the values fill it. This is how a model output that breaks its contract is reported.
absl::Status CheckShape(const Tensor& tensor, const std::vector<int64_t>& expected, absl::string_view model);

// The output called `name` among `outputs`; INTERNAL when the model did not return it.
absl::StatusOr<const Tensor*> FindTensor(const std::vector<Tensor>& outputs, absl::string_view name,
                                         absl::string_view model);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_TENSOR_H_
