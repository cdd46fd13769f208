#include "services/grounding/backends/model/query_embeddings.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace exs2d::grounding {

std::string QueryEmbeddings::Normalize(absl::string_view query) {
  std::vector<std::string> words = absl::StrSplit(absl::AsciiStrToLower(query), ' ', absl::SkipWhitespace());
  return absl::StrJoin(words, " ");
}

absl::StatusOr<std::unique_ptr<QueryEmbeddings>> QueryEmbeddings::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::InvalidArgumentError(absl::StrCat("model.detector.query_embeddings: cannot read '", path, "'"));
  std::stringstream text;
  text << in.rdbuf();
  return FromJson(text.str(), path);
}

absl::StatusOr<std::unique_ptr<QueryEmbeddings>> QueryEmbeddings::FromJson(absl::string_view json,
                                                                          absl::string_view source) {
  auto error = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat("model.detector.query_embeddings '", source, "': ", why));
  };
  std::unique_ptr<QueryEmbeddings> out(new QueryEmbeddings());
  out->source_ = std::string(source);
  try {
    const nlohmann::json doc = nlohmann::json::parse(json.begin(), json.end());
    out->dim_ = doc.at("dim").get<int>();
    if (out->dim_ < 1 || out->dim_ > 65536) return error("dim must be in 1..65536");
    for (const auto& [query, values] : doc.at("queries").items()) {
      std::vector<float> v = values.get<std::vector<float>>();
      if (static_cast<int>(v.size()) != out->dim_) {
        return error(absl::StrCat("\"", query, "\" has ", v.size(), " values, dim is ", out->dim_));
      }
      double norm = 0.0;
      for (float x : v) norm += static_cast<double>(x) * x;
      norm = std::sqrt(norm);
      if (!(norm > 0.0) || !std::isfinite(norm)) return error(absl::StrCat("\"", query, "\" is not a usable vector"));
      for (float& x : v) x = static_cast<float>(x / norm);
      out->table_[Normalize(query)] = std::move(v);
    }
  } catch (const nlohmann::json::exception& e) {
    return error(e.what());
  }
  return out;
}

absl::StatusOr<const std::vector<float>*> QueryEmbeddings::Find(absl::string_view query) const {
  auto it = table_.find(Normalize(query));
  if (it == table_.end()) {
    return absl::InvalidArgumentError(absl::StrCat("no text embedding for query \"", query, "\" in '", source_,
                                                   "' (export it with the text tower, see services/grounding/README.md)"));
  }
  return &it->second;
}

}  // namespace exs2d::grounding
