#include "services/grounding/grounding_config.h"

#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/backends/model/model_grounder.h"
#include "services/grounding/backends/oracle/oracle_grounder.h"

namespace exs2d::grounding {
namespace {

absl::StatusOr<cv::Vec3b> ReadRgb(ConfigReader& reader, const std::string& key, const cv::Vec3b& fallback) {
  ASSIGN_OR_RETURN(std::vector<std::string> values,
                   reader.GetStringList(key, std::vector<std::string>{std::to_string(fallback[0]),
                                                                      std::to_string(fallback[1]),
                                                                      std::to_string(fallback[2])}));
  cv::Vec3b rgb;
  int value = 0;
  if (values.size() != 3) return ConfigReader::KeyError(key, "expected three values [r, g, b]");
  for (int i = 0; i < 3; ++i) {
    if (!absl::SimpleAtoi(values[i], &value) || value < 0 || value > 255) {
      return ConfigReader::KeyError(key, absl::StrCat("'", values[i], "' is not an 8-bit value"));
    }
    rgb[i] = static_cast<uint8_t>(value);
  }
  return rgb;
}

absl::StatusOr<std::vector<NamedColor>> ReadColors(ConfigReader& reader, const std::string& key,
                                                   std::vector<NamedColor> fallback) {
  ASSIGN_OR_RETURN(int count, reader.GetSequenceSize(key));
  if (count == 0) return fallback;
  std::vector<NamedColor> colors;
  for (int i = 0; i < count; ++i) {
    const std::string item = absl::StrCat(key, ".", i);
    NamedColor color;
    ASSIGN_OR_RETURN(color.name, reader.GetString(item + ".name"));
    ASSIGN_OR_RETURN(color.rgb, ReadRgb(reader, item + ".rgb", {0, 0, 0}));
    colors.push_back(std::move(color));
  }
  return colors;
}

absl::Status ReadClassical(ConfigReader& reader, ClassicalConfig& c) {
  const std::string p = "classical.";
  ASSIGN_OR_RETURN(c.pixel_size_m, reader.GetDouble(p + "pixel_size_m", 1e-4, 0.1, c.pixel_size_m));
  ASSIGN_OR_RETURN(c.max_grid_pixels, reader.GetInt(p + "max_grid_pixels", 1, int64_t{16} << 20, c.max_grid_pixels));
  ASSIGN_OR_RETURN(int64_t cache, reader.GetInt(p + "scene_cache_capacity", 0, 1024, c.scene_cache_capacity));
  c.scene_cache_capacity = static_cast<int>(cache);
  ASSIGN_OR_RETURN(c.heightmap.floor_tolerance_m,
                   reader.GetDouble(p + "floor_tolerance_m", 0.0, 0.05, c.heightmap.floor_tolerance_m));
  ASSIGN_OR_RETURN(c.palette, ReadColors(reader, p + "palette", c.palette));
  ASSIGN_OR_RETURN(c.background[0].rgb, ReadRgb(reader, p + "table_rgb", c.background[0].rgb));
  ASSIGN_OR_RETURN(c.background[1].rgb, ReadRgb(reader, p + "hole_rgb", c.background[1].rgb));
  ASSIGN_OR_RETURN(c.lightness_weight, reader.GetDouble(p + "lightness_weight", 0.01, 1.0, c.lightness_weight));
  ASSIGN_OR_RETURN(c.max_color_distance, reader.GetDouble(p + "max_color_distance", 1.0, 200.0, c.max_color_distance));
  ASSIGN_OR_RETURN(c.block_size_m, reader.GetDouble(p + "block_size_m", 0.005, 0.5, c.block_size_m));
  ASSIGN_OR_RETURN(c.bowl_min_size_m, reader.GetDouble(p + "bowl_min_size_m", 0.01, 1.0, c.bowl_min_size_m));
  ASSIGN_OR_RETURN(c.bowl_wall_height_m, reader.GetDouble(p + "bowl_wall_height_m", 0.001, 0.5, c.bowl_wall_height_m));
  ASSIGN_OR_RETURN(c.zone_max_height_m, reader.GetDouble(p + "zone_max_height_m", 0.0005, 0.1, c.zone_max_height_m));
  ASSIGN_OR_RETURN(c.zone_min_size_m, reader.GetDouble(p + "zone_min_size_m", 0.01, 1.0, c.zone_min_size_m));
  ASSIGN_OR_RETURN(c.kit_min_area_m2, reader.GetDouble(p + "kit_min_area_m2", 1e-4, 1.0, c.kit_min_area_m2));
  ASSIGN_OR_RETURN(c.kit_max_height_m, reader.GetDouble(p + "kit_max_height_m", 0.001, 0.1, c.kit_max_height_m));
  ASSIGN_OR_RETURN(c.min_object_area_m2, reader.GetDouble(p + "min_object_area_m2", 1e-6, 0.1, c.min_object_area_m2));
  ASSIGN_OR_RETURN(c.kit_hole_inflate_m, reader.GetDouble(p + "kit_hole_inflate_m", 0.0, 0.019, c.kit_hole_inflate_m));
  ASSIGN_OR_RETURN(c.min_shape_score, reader.GetDouble(p + "min_shape_score", 0.0, 1.0, c.min_shape_score));
  ASSIGN_OR_RETURN(c.fixed_mask_size_m, reader.GetDouble(p + "fixed_mask_size_m", 0.005, 1.0, c.fixed_mask_size_m));
  ASSIGN_OR_RETURN(c.refine_crop_size_m, reader.GetDouble(p + "refine_crop_size_m", 0.01, 1.0, c.refine_crop_size_m));
  const std::string q = p + "gripper.";
  ASSIGN_OR_RETURN(c.gripper_grasps, reader.GetBool(q + "enabled", c.gripper_grasps));
  GripperGeometry& g = c.gripper;
  ASSIGN_OR_RETURN(g.stroke_m, reader.GetDouble(q + "stroke_m", 1e-3, 0.25, g.stroke_m));
  ASSIGN_OR_RETURN(g.finger_width_m, reader.GetDouble(q + "finger_width_m", 1e-3, 0.1, g.finger_width_m));
  ASSIGN_OR_RETURN(g.finger_thickness_m,
                   reader.GetDouble(q + "finger_thickness_m", 1e-3, 0.05, g.finger_thickness_m));
  ASSIGN_OR_RETURN(g.grasp_depth_m, reader.GetDouble(q + "grasp_depth_m", 1e-3, 0.2, g.grasp_depth_m));
  ASSIGN_OR_RETURN(g.clearance_m, reader.GetDouble(q + "clearance_m", 0.0, 0.05, g.clearance_m));
  return absl::OkStatus();
}

absl::Status ReadModel(ConfigReader& reader, ModelBackendConfig& m) {
  const std::string p = "model.";
  ASSIGN_OR_RETURN(m.runtime, reader.GetEnum(p + "runtime", {"onnx", "kserve"}, m.runtime));
  for (auto& [name, location] : {std::pair<const char*, ModelLocation*>{"detector", &m.detector},
                                 {"segmenter", &m.segmenter}, {"pick", &m.pick}, {"place", &m.place}}) {
    ASSIGN_OR_RETURN(location->onnx_path, reader.GetString(absl::StrCat(p, name, ".onnx_path"), location->onnx_path));
    ASSIGN_OR_RETURN(location->served_name,
                     reader.GetString(absl::StrCat(p, name, ".served_name"), location->served_name));
  }
  ASSIGN_OR_RETURN(int64_t instances, reader.GetInt(p + "onnx.instances", 1, 64, m.onnx_instances));
  m.onnx_instances = static_cast<int>(instances);
  ASSIGN_OR_RETURN(m.kserve_target, reader.GetString(p + "kserve.target", m.kserve_target));
  ASSIGN_OR_RETURN(m.kserve_model_version, reader.GetString(p + "kserve.model_version", m.kserve_model_version));
  ASSIGN_OR_RETURN(m.kserve_timeout_s, reader.GetDouble(p + "kserve.timeout_s", 0.01, 600, m.kserve_timeout_s));
  ASSIGN_OR_RETURN(m.ready_timeout_s, reader.GetDouble(p + "kserve.ready_timeout_s", 0.0, 3600, m.ready_timeout_s));
  ASSIGN_OR_RETURN(int64_t detector_size, reader.GetInt(p + "detector.input_size", 16, 4096, m.detector_input_size));
  m.detector_input_size = static_cast<int>(detector_size);
  ASSIGN_OR_RETURN(int64_t segmenter_size,
                   reader.GetInt(p + "segmenter.input_size", 16, 4096, m.segmenter_input_size));
  m.segmenter_input_size = static_cast<int>(segmenter_size);
  ASSIGN_OR_RETURN(int64_t rotations, reader.GetInt(p + "place.rotations", 1, 360, m.rotations));
  m.rotations = static_cast<int>(rotations);
  ASSIGN_OR_RETURN(m.query_embeddings_path, reader.GetString(p + "detector.query_embeddings", m.query_embeddings_path));
  ASSIGN_OR_RETURN(m.detection_threshold,
                   reader.GetDouble(p + "detector.threshold", 0.0, 1.0, m.detection_threshold));
  ASSIGN_OR_RETURN(m.nms_iou, reader.GetDouble(p + "detector.nms_iou", 0.0, 1.0, m.nms_iou));
  ASSIGN_OR_RETURN(m.describe_queries, reader.GetStringList(p + "describe_queries", m.describe_queries));
  ASSIGN_OR_RETURN(m.pixel_size_m, reader.GetDouble(p + "pixel_size_m", 1e-4, 0.1, m.pixel_size_m));
  ASSIGN_OR_RETURN(m.fixed_mask_size_m, reader.GetDouble(p + "fixed_mask_size_m", 0.005, 1.0, m.fixed_mask_size_m));
  ASSIGN_OR_RETURN(m.refine_crop_size_m, reader.GetDouble(p + "refine_crop_size_m", 0.01, 1.0, m.refine_crop_size_m));
  return absl::OkStatus();
}

absl::Status ReadLearned(ConfigReader& reader, learned::LearnedConfig& l) {
  const std::string p = "learned.";
  ASSIGN_OR_RETURN(l.model_path, reader.GetString(p + "model_path", l.model_path));
  ASSIGN_OR_RETURN(int64_t threads, reader.GetInt(p + "threads", 1, 64, l.threads));
  l.threads = static_cast<int>(threads);
  ASSIGN_OR_RETURN(l.fixed_mask_size_m, reader.GetDouble(p + "fixed_mask_size_m", 0.005, 1.0, l.fixed_mask_size_m));
  ASSIGN_OR_RETURN(l.refine_crop_size_m, reader.GetDouble(p + "refine_crop_size_m", 0.01, 1.0, l.refine_crop_size_m));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<GroundingConfig> ReadGroundingConfig(ConfigReader& reader) {
  GroundingConfig config;
  ASSIGN_OR_RETURN(config.backend, GroundingBackends().ReadName(reader, config.backend));
  ASSIGN_OR_RETURN(int64_t max_pixels, reader.GetInt("limits.max_image_pixels", 1, int64_t{8192} * 8192,
                                                     config.service.image_limits.max_pixels));
  config.service.image_limits.max_pixels = max_pixels;
  ASSIGN_OR_RETURN(int64_t max_queries, reader.GetInt("limits.max_queries", 1, 1024, config.service.max_queries));
  config.service.max_queries = static_cast<int>(max_queries);
  ASSIGN_OR_RETURN(config.service.max_heightmap_pixels,
                   reader.GetInt("limits.max_heightmap_pixels", 1, int64_t{16} << 20,
                                 config.service.max_heightmap_pixels));
  ASSIGN_OR_RETURN(int64_t kept, reader.GetInt("limits.observation_store_capacity", 0, 64,
                                               config.service.observation_store_capacity));
  config.service.observation_store_capacity = static_cast<int>(kept);
  // Both sections are read whatever the backend, so a typo in the unused one is still reported.
  RETURN_IF_ERROR(ReadClassical(reader, config.classical));
  RETURN_IF_ERROR(ReadModel(reader, config.model));
  RETURN_IF_ERROR(ReadLearned(reader, config.learned));
  config.learned.detection = config.classical;
  RETURN_IF_ERROR(ReadOracleConfig(reader, config.oracle));
  return config;
}

const GrounderRegistry& GroundingBackends() {
  static const GrounderRegistry* const registry = [] {
    auto* backends = new GrounderRegistry("grounding backend", "backend");
    // Each Create's StatusOr<std::unique_ptr<ItsGrounder>> converts to the registry's product.
    backends->Register("classical", [](const GroundingConfig& config) {
      return ClassicalGrounder::Create(config.classical);
    });
    backends->Register("model",
                       [](const GroundingConfig& config) { return ModelGrounder::Create(config.model); });
    backends->Register("learned", [](const GroundingConfig& config) {
      return learned::LearnedGrounder::Create(config.learned);
    });
    backends->Register("oracle",
                       [](const GroundingConfig& config) { return OracleGrounder::Create(config.oracle); });
    return backends;
  }();
  return *registry;
}

absl::StatusOr<std::unique_ptr<Grounder>> CreateGrounder(const GroundingConfig& config) {
  return GroundingBackends().Create(config.backend, config);
}

}  // namespace exs2d::grounding
