#include "services/grounding/backends/learned/model_file.h"

#include <cstdio>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"

namespace exs2d::grounding::learned {
namespace {

constexpr char kMetadataKey[] = "exs2d.metadata";

std::string ShapeString(const torch::IntArrayRef sizes) { return absl::StrCat("[", absl::StrJoin(sizes, ", "), "]"); }

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

nlohmann::json ShapeToJson(const NetworkShape& shape) {
  return {{"vocabulary_size", shape.vocabulary_size},
          {"embedding_dim", shape.embedding_dim},
          {"channels", {shape.channels[0], shape.channels[1], shape.channels[2], shape.channels[3]}},
          {"rotations", shape.rotations},
          {"crop_px", shape.crop_px},
          {"rotation_channels", shape.rotation_channels},
          {"rotation_guidance", shape.rotation_guidance}};
}

absl::StatusOr<NetworkShape> ShapeFromJson(const nlohmann::json& json, const std::string& path) {
  NetworkShape shape;
  auto positive = [&](const char* key, int& out, int max) -> absl::Status {
    if (!json.contains(key) || !json[key].is_number_integer()) {
      return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata network.", key, " missing"));
    }
    const int64_t value = json[key].get<int64_t>();
    if (value <= 0 || value > max) {
      return absl::InvalidArgumentError(
          absl::StrCat("model file ", path, ": metadata network.", key, " = ", value, " is outside 1..", max));
    }
    out = static_cast<int>(value);
    return absl::OkStatus();
  };
  RETURN_IF_ERROR(positive("vocabulary_size", shape.vocabulary_size, 100000));
  RETURN_IF_ERROR(positive("embedding_dim", shape.embedding_dim, 1024));
  RETURN_IF_ERROR(positive("rotations", shape.rotations, 360));
  RETURN_IF_ERROR(positive("crop_px", shape.crop_px, 512));
  RETURN_IF_ERROR(positive("rotation_channels", shape.rotation_channels, 512));
  if (shape.crop_px % 8 != 0) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata network.crop_px must be a multiple of 8"));
  }
  if (json.contains("rotation_guidance")) {  // Absent in model files from before it: no guidance.
    if (!json["rotation_guidance"].is_boolean()) {
      return absl::InvalidArgumentError(
          absl::StrCat("model file ", path, ": metadata network.rotation_guidance is not a boolean"));
    }
    shape.rotation_guidance = json["rotation_guidance"].get<bool>();
  }
  const nlohmann::json& channels = json.value("channels", nlohmann::json());
  if (!channels.is_array() || channels.size() != 4) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata network.channels must list 4 integers"));
  }
  for (int i = 0; i < 4; ++i) {
    if (!channels[i].is_number_integer() || channels[i].get<int64_t>() <= 0 || channels[i].get<int64_t>() > 1024) {
      return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata network.channels[", i, "] is not in 1..1024"));
    }
    shape.channels[i] = channels[i].get<int>();
  }
  return shape;
}

}  // namespace

absl::Status SaveModel(const std::string& path, GroundingNetwork& network, const SubtaskVocabulary& vocabulary,
                       const nlohmann::json& training) {
  const nlohmann::json metadata = {{"format", "exs2d-learned-grounding"},
                                   {"version", kModelFormatVersion},
                                   {"network", ShapeToJson(network->shape())},
                                   {"vocabulary", vocabulary.tokens()},
                                   {"training", training}};
  const std::string temporary = absl::StrCat(path, ".tmp");
  try {
    torch::serialize::OutputArchive archive;
    archive.write(kMetadataKey, c10::IValue(metadata.dump()));
    for (const auto& item : network->named_parameters()) archive.write(item.key(), item.value().detach());
    for (const auto& item : network->named_buffers()) archive.write(item.key(), item.value().detach(), true);
    archive.save_to(temporary);
  } catch (const c10::Error& error) {
    return absl::InternalError(absl::StrCat("model file ", path, ": cannot write: ", FirstLine(error.what())));
  }
  std::error_code code;
  std::filesystem::rename(temporary, path, code);
  if (code) return absl::InternalError(absl::StrCat("model file ", path, ": cannot rename into place: ", code.message()));
  return absl::OkStatus();
}

absl::StatusOr<LoadedModel> LoadModel(const std::string& path) {
  std::error_code code;
  if (path.empty()) return absl::InvalidArgumentError("model file: no path configured");
  if (!std::filesystem::is_regular_file(path, code)) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": not found"));
  }
  torch::serialize::InputArchive archive;
  nlohmann::json metadata;
  try {
    archive.load_from(path);
    c10::IValue value;
    if (!archive.try_read(kMetadataKey, value) || !value.isString()) {
      return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": no ", kMetadataKey, " entry"));
    }
    metadata = nlohmann::json::parse(value.toStringRef());
  } catch (const c10::Error& error) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path,
                                                   ": not a readable model archive (truncated or damaged?): ",
                                                   FirstLine(error.what())));
  } catch (const nlohmann::json::exception& error) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata is not JSON: ", error.what()));
  }
  if (!metadata.is_object() || metadata.value("format", "") != "exs2d-learned-grounding") {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata format is not exs2d-learned-grounding"));
  }
  if (metadata.value("version", 0) != kModelFormatVersion) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": format version ", metadata.value("version", 0),
                                                   " is not the supported ", kModelFormatVersion));
  }
  ASSIGN_OR_RETURN(NetworkShape shape, ShapeFromJson(metadata.value("network", nlohmann::json::object()), path));
  const nlohmann::json& tokens = metadata.value("vocabulary", nlohmann::json());
  if (!tokens.is_array()) return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": metadata vocabulary missing"));
  std::vector<std::string> words;
  for (const nlohmann::json& token : tokens) {
    if (!token.is_string()) return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": vocabulary entry is not a string"));
    words.push_back(token.get<std::string>());
  }
  absl::StatusOr<SubtaskVocabulary> vocabulary = SubtaskVocabulary::FromTokens(words);
  if (!vocabulary.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": ", vocabulary.status().message()));
  }
  if (vocabulary->size() != shape.vocabulary_size) {
    return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": ", vocabulary->size(),
                                                   " vocabulary entries (with padding) but network.vocabulary_size ",
                                                   shape.vocabulary_size));
  }
  LoadedModel model;
  model.network = GroundingNetwork(shape);
  model.vocabulary = std::move(*vocabulary);
  model.training = metadata.value("training", nlohmann::json::object());
  torch::NoGradGuard no_grad;
  auto load = [&](const std::string& name, torch::Tensor& target, bool buffer) -> absl::Status {
    torch::Tensor stored;
    try {
      if (!archive.try_read(name, stored, buffer)) {
        return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": tensor ", name, " missing"));
      }
    } catch (const c10::Error& error) {
      return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": tensor ", name, " unreadable: ",
                                                     FirstLine(error.what())));
    }
    if (stored.sizes() != target.sizes() || stored.scalar_type() != target.scalar_type()) {
      return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": tensor ", name, " has shape ",
                                                     ShapeString(stored.sizes()), ", the network needs ",
                                                     ShapeString(target.sizes())));
    }
    if (!torch::isfinite(stored).all().item<bool>()) {
      return absl::InvalidArgumentError(absl::StrCat("model file ", path, ": tensor ", name, " holds non-finite values"));
    }
    target.copy_(stored);
    return absl::OkStatus();
  };
  for (auto& item : model.network->named_parameters()) RETURN_IF_ERROR(load(item.key(), item.value(), false));
  for (auto& item : model.network->named_buffers()) RETURN_IF_ERROR(load(item.key(), item.value(), true));
  model.network->eval();
  return model;
}

}  // namespace exs2d::grounding::learned
