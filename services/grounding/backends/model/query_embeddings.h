// Text embeddings of detector queries ("red block", "E hole"), exported offline from OWL-ViT's text tower
// (README.md). File format (JSON): {"dim": D, "queries": {"red block": [D floats], ...}}. Lookup is
// case-insensitive and collapses whitespace; vectors are L2-normalised on load.
//
// Thread-safety: immutable after Load.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_QUERY_EMBEDDINGS_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_QUERY_EMBEDDINGS_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::grounding {

class QueryEmbeddings {
 public:
  // INVALID_ARGUMENT naming the file for an unreadable file, bad JSON, a wrong dimension or a zero vector.
  static absl::StatusOr<std::unique_ptr<QueryEmbeddings>> Load(const std::string& path);
  static absl::StatusOr<std::unique_ptr<QueryEmbeddings>> FromJson(absl::string_view json, absl::string_view source);

  int dim() const { return dim_; }
  // The normalised embedding; INVALID_ARGUMENT "no text embedding for query ..." when the table lacks it.
  absl::StatusOr<const std::vector<float>*> Find(absl::string_view query) const;
  static std::string Normalize(absl::string_view query);

 private:
  QueryEmbeddings() = default;
  int dim_ = 0;
  std::string source_;
  std::map<std::string, std::vector<float>> table_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_QUERY_EMBEDDINGS_H_
