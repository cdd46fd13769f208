#include "common/demos/demo_records.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status/status_macros.h"

namespace exs2d::demos::internal {
namespace {

using nlohmann::json;

// Reads typed keys of one JSON object, naming the file and the dotted key path in every error.
class Fields {
 public:
  Fields(const json& object, std::string where, std::string prefix)
      : object_(object), where_(std::move(where)), prefix_(std::move(prefix)) {}

  static absl::StatusOr<Fields> Of(const json& value, absl::string_view where, absl::string_view prefix) {
    if (!value.is_object()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": ", prefix.empty() ? "record" : prefix, ": expected a JSON object"));
    }
    return Fields(value, std::string(where), std::string(prefix));
  }

  std::string Path(absl::string_view key) const {
    return prefix_.empty() ? std::string(key) : absl::StrCat(prefix_, ".", key);
  }

  absl::Status Error(absl::string_view key, absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat(where_, ": ", Path(key), ": ", what));
  }

  absl::StatusOr<const json*> Get(absl::string_view key) const {
    auto it = object_.find(std::string(key));
    if (it == object_.end()) return Error(key, "missing key");
    return &*it;
  }

  absl::StatusOr<double> Number(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    return NumberValue(*value, key);
  }

  // null = unknown.
  absl::StatusOr<std::optional<double>> OptionalNumber(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (value->is_null()) return std::optional<double>();
    ASSIGN_OR_RETURN(double number, NumberValue(*value, key));
    return std::optional<double>(number);
  }

  absl::StatusOr<int64_t> Int(absl::string_view key, int64_t min, int64_t max) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_number_integer()) return Error(key, "expected an integer");
    int64_t number = 0;
    if (value->is_number_unsigned()) {
      const uint64_t u = value->get<uint64_t>();
      if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) return Error(key, "out of range");
      number = static_cast<int64_t>(u);
    } else {
      number = value->get<int64_t>();
    }
    if (number < min || number > max)
      return Error(key, absl::StrCat(number, " is outside [", min, ", ", max, "]"));
    return number;
  }

  absl::StatusOr<uint64_t> Uint64(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_number_unsigned()) return Error(key, "expected a non-negative integer");
    return value->get<uint64_t>();
  }

  absl::StatusOr<std::string> String(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_string()) return Error(key, "expected a string");
    return value->get<std::string>();
  }

  absl::StatusOr<bool> Bool(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_boolean()) return Error(key, "expected true or false");
    return value->get<bool>();
  }

  absl::StatusOr<std::vector<std::string>> StringList(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_array()) return Error(key, "expected an array of strings");
    std::vector<std::string> out;
    for (size_t i = 0; i < value->size(); ++i) {
      if (!(*value)[i].is_string()) return Error(absl::StrCat(key, "[", i, "]"), "expected a string");
      out.push_back((*value)[i].get<std::string>());
    }
    return out;
  }

  absl::StatusOr<Eigen::Vector3d> Vector3(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_array() || value->size() != 3) return Error(key, "expected an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      ASSIGN_OR_RETURN(out[i], NumberValue((*value)[i], absl::StrCat(key, "[", i, "]")));
    }
    return out;
  }

  absl::StatusOr<Fields> Object(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    return Of(*value, where_, Path(key));
  }

  absl::StatusOr<const json*> Array(absl::string_view key) const {
    ASSIGN_OR_RETURN(const json* value, Get(key));
    if (!value->is_array()) return Error(key, "expected an array");
    return value;
  }

  const std::string& where() const { return where_; }

 private:
  absl::StatusOr<double> NumberValue(const json& value, absl::string_view key) const {
    if (!value.is_number())
      return Error(key, value.is_null()
                            ? "null where a finite number is required (a NaN or infinity written as null?)"
                            : "expected a number");
    const double number = value.get<double>();
    if (!std::isfinite(number)) return Error(key, "not a finite number");
    return number;
  }

  const json& object_;
  std::string where_;
  std::string prefix_;
};

json Vector3Json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

absl::Status CheckFinite(double value, absl::string_view field) {
  if (std::isfinite(value)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": not a finite number"));
}

absl::Status CheckFinite(const Eigen::Vector3d& v, absl::string_view field) {
  for (int i = 0; i < 3; ++i) RETURN_IF_ERROR(CheckFinite(v[i], absl::StrCat(field, "[", i, "]")));
  return absl::OkStatus();
}

absl::Status CheckReward(const std::optional<double>& reward, absl::string_view field) {
  if (!reward.has_value()) return absl::OkStatus();
  RETURN_IF_ERROR(CheckFinite(*reward, field));
  if (*reward < 0.0 || *reward > 1.0) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", *reward, " is outside [0, 1]"));
  }
  return absl::OkStatus();
}

bool IsIdCharacter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == '-';
}

absl::Status CheckSplit(absl::string_view split, absl::string_view field) {
  if (split == "train" || split == "eval") return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": \"", split, "\" is not \"train\" or \"eval\""));
}

absl::StatusOr<DemoSource> ParseSource(absl::string_view name, const Fields& fields, absl::string_view key) {
  if (name == DemoSourceName(DemoSource::kSimOracle)) return DemoSource::kSimOracle;
  if (name == DemoSourceName(DemoSource::kKinesthetic)) return DemoSource::kKinesthetic;
  return fields.Error(key, absl::StrCat("unknown source \"", name, "\" (known: sim-oracle, kinesthetic)"));
}

absl::StatusOr<domain::ObjectCategory> Category(const Fields& fields, absl::string_view key) {
  ASSIGN_OR_RETURN(std::string name, fields.String(key));
  absl::StatusOr<domain::ObjectCategory> category = domain::ParseCategory(name);
  if (!category.ok()) return fields.Error(key, absl::StrCat("unknown category \"", name, "\""));
  return *category;
}

json ObjectRefJson(const domain::ObjectRef& ref) {
  return json{{"object_id", ref.object_id},
              {"category", std::string(domain::CategoryName(ref.category))},
              {"color", ref.color},
              {"label", ref.label},
              {"description", ref.description}};
}

absl::StatusOr<domain::ObjectRef> ParseObjectRef(const Fields& fields) {
  domain::ObjectRef ref;
  ASSIGN_OR_RETURN(ref.object_id, fields.String("object_id"));
  ASSIGN_OR_RETURN(ref.category, Category(fields, "category"));
  ASSIGN_OR_RETURN(ref.color, fields.String("color"));
  ASSIGN_OR_RETURN(ref.label, fields.String("label"));
  ASSIGN_OR_RETURN(ref.description, fields.String("description"));
  return ref;
}

json PoseJson(const DemoPose& pose) {
  return json{
      {"position_m", Vector3Json(pose.position_m)}, {"yaw_rad", pose.yaw_rad}, {"object_id", pose.object_id}};
}

absl::StatusOr<DemoPose> ParsePose(const Fields& fields) {
  DemoPose pose;
  ASSIGN_OR_RETURN(pose.position_m, fields.Vector3("position_m"));
  ASSIGN_OR_RETURN(pose.yaw_rad, fields.Number("yaw_rad"));
  ASSIGN_OR_RETURN(pose.object_id, fields.String("object_id"));
  return pose;
}

json ImageRefJson(const ImageFileRef& ref) {
  return json{{"file", ref.file}, {"bytes", ref.bytes}, {"fnv1a64", ref.fnv1a64}};
}

absl::StatusOr<ImageFileRef> ParseImageRef(const Fields& fields) {
  ImageFileRef ref;
  ASSIGN_OR_RETURN(ref.file, fields.String("file"));
  absl::Status name = ValidatePlainFileName(ref.file, fields.Path("file"));
  if (!name.ok()) return absl::InvalidArgumentError(absl::StrCat(fields.where(), ": ", name.message()));
  ASSIGN_OR_RETURN(ref.bytes, fields.Int("bytes", 1, std::numeric_limits<int64_t>::max()));
  ASSIGN_OR_RETURN(ref.fnv1a64, fields.String("fnv1a64"));
  if (ref.fnv1a64.size() != 16 || ref.fnv1a64.find_first_not_of("0123456789abcdef") != std::string::npos) {
    return fields.Error("fnv1a64", "expected 16 lower-case hex digits");
  }
  return ref;
}

json TruthJson(const TruthObject& object) {
  return json{{"id", object.id},
              {"category", std::string(domain::CategoryName(object.category))},
              {"color", object.color},
              {"label", object.label},
              {"description", object.description},
              {"movable", object.movable},
              {"position_m", Vector3Json(object.position_m)},
              {"yaw_rad", object.yaw_rad},
              {"size_m", Vector3Json(object.size_m)}};
}

absl::StatusOr<TruthObject> ParseTruth(const Fields& fields) {
  TruthObject object;
  ASSIGN_OR_RETURN(object.id, fields.String("id"));
  ASSIGN_OR_RETURN(object.category, Category(fields, "category"));
  ASSIGN_OR_RETURN(object.color, fields.String("color"));
  ASSIGN_OR_RETURN(object.label, fields.String("label"));
  ASSIGN_OR_RETURN(object.description, fields.String("description"));
  ASSIGN_OR_RETURN(object.movable, fields.Bool("movable"));
  ASSIGN_OR_RETURN(object.position_m, fields.Vector3("position_m"));
  ASSIGN_OR_RETURN(object.yaw_rad, fields.Number("yaw_rad"));
  ASSIGN_OR_RETURN(object.size_m, fields.Vector3("size_m"));
  for (int i = 0; i < 3; ++i) {
    if (object.size_m[i] < 0) return fields.Error(absl::StrCat("size_m[", i, "]"), "negative size");
  }
  return object;
}

json OptionalJson(const std::optional<double>& value) {
  return value.has_value() ? json(*value) : json(nullptr);
}

absl::Status CheckIntrinsics(const geometry::CameraIntrinsics& k, absl::string_view field) {
  if (k.width_px <= 0 || k.height_px <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".width/height: must be positive"));
  }
  for (auto [value, name] : {std::pair<double, const char*>{k.fx_px, "fx_px"}, {k.fy_px, "fy_px"}}) {
    if (!(std::isfinite(value) && value > 0)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".", name, ": must be finite and > 0"));
    }
  }
  if (!(std::isfinite(k.cx_px) && k.cx_px >= 0 && k.cx_px <= k.width_px)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".cx_px: must lie in [0, width]"));
  }
  if (!(std::isfinite(k.cy_px) && k.cy_px >= 0 && k.cy_px <= k.height_px)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".cy_px: must lie in [0, height]"));
  }
  if (!(std::isfinite(k.depth_min_m) && std::isfinite(k.depth_max_m) && k.depth_min_m >= 0 &&
        k.depth_max_m > k.depth_min_m)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".depth_min_m/depth_max_m: need 0 <= min < max, finite"));
  }
  return absl::OkStatus();
}

absl::Status CheckWorkspace(const WorkspaceBounds& w, absl::string_view field) {
  const std::pair<double, double> ranges[] = {
      {w.x_min_m, w.x_max_m}, {w.y_min_m, w.y_max_m}, {w.z_min_m, w.z_max_m}};
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!(std::isfinite(ranges[i].first) && std::isfinite(ranges[i].second) &&
          ranges[i].first < ranges[i].second)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".", names[i], "_min_m/", names[i], "_max_m: need finite min < max"));
    }
  }
  return absl::OkStatus();
}

// Prefixes a status from a Check* helper (which names the field) with the file.
absl::Status InFile(absl::string_view where, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(where, ": ", status.message()));
}

}  // namespace

std::string ColorFileName(int index) { return absl::StrFormat("step_%03d_color.png", index); }
std::string DepthFileName(int index) { return absl::StrFormat("step_%03d_depth.png", index); }

std::string Fnv1a64Hex(absl::string_view bytes) {
  uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return absl::StrFormat("%016x", hash);
}

absl::Status ValidateEpisodeId(absl::string_view id, absl::string_view field) {
  if (id.empty() || id == "." || id == ".." ||
      !std::all_of(id.begin(), id.end(), [](char c) { return IsIdCharacter(c); })) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": \"", id, "\" must be non-empty [A-Za-z0-9_.-], not \".\" or \"..\""));
  }
  return absl::OkStatus();
}

absl::Status ValidatePlainFileName(absl::string_view name, absl::string_view field) {
  return ValidateEpisodeId(name, field);
}

absl::Status ValidateHeader(const EpisodeHeader& header, absl::string_view field) {
  RETURN_IF_ERROR(ValidateEpisodeId(header.id, absl::StrCat(field, ".id")));
  if (header.family.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".family: required"));
  RETURN_IF_ERROR(CheckSplit(header.split, absl::StrCat(field, ".split")));
  RETURN_IF_ERROR(CheckWorkspace(header.workspace, absl::StrCat(field, ".workspace")));
  RETURN_IF_ERROR(CheckIntrinsics(header.intrinsics, absl::StrCat(field, ".intrinsics")));
  const Eigen::Matrix4d pose = header.camera_in_world.matrix();
  if (!pose.allFinite())
    return absl::InvalidArgumentError(absl::StrCat(field, ".camera_in_world: not finite"));
  const Eigen::Matrix3d r = header.camera_in_world.linear();
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || r.determinant() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".camera_in_world: rotation is not a proper rotation"));
  }
  return absl::OkStatus();
}

absl::Status ValidateStepValues(const DemoStep& step, absl::string_view field) {
  RETURN_IF_ERROR(CheckFinite(step.pick.position_m, absl::StrCat(field, ".pick.position_m")));
  RETURN_IF_ERROR(CheckFinite(step.pick.yaw_rad, absl::StrCat(field, ".pick.yaw_rad")));
  RETURN_IF_ERROR(CheckFinite(step.place.position_m, absl::StrCat(field, ".place.position_m")));
  RETURN_IF_ERROR(CheckFinite(step.place.yaw_rad, absl::StrCat(field, ".place.yaw_rad")));
  if (step.subtask.id.empty())
    return absl::InvalidArgumentError(absl::StrCat(field, ".subtask.id: required"));
  for (size_t i = 0; i < step.truth.size(); ++i) {
    const std::string object_field = absl::StrCat(field, ".truth[", i, "]");
    const TruthObject& object = step.truth[i];
    if (object.id.empty()) return absl::InvalidArgumentError(absl::StrCat(object_field, ".id: required"));
    RETURN_IF_ERROR(CheckFinite(object.position_m, absl::StrCat(object_field, ".position_m")));
    RETURN_IF_ERROR(CheckFinite(object.yaw_rad, absl::StrCat(object_field, ".yaw_rad")));
    RETURN_IF_ERROR(CheckFinite(object.size_m, absl::StrCat(object_field, ".size_m")));
    if ((object.size_m.array() < 0).any()) {
      return absl::InvalidArgumentError(absl::StrCat(object_field, ".size_m: negative size"));
    }
  }
  RETURN_IF_ERROR(CheckReward(step.reward_before, absl::StrCat(field, ".reward_before")));
  RETURN_IF_ERROR(CheckReward(step.reward_after, absl::StrCat(field, ".reward_after")));
  return absl::OkStatus();
}

json ToJson(const DatasetRecord& dataset) {
  return json{{"format", std::string(kFormatName)},
              {"version", kFormatVersion},
              {"source", std::string(DemoSourceName(dataset.info.source))},
              {"split", dataset.info.split},
              {"seed", dataset.info.seed},
              {"families", dataset.info.families},
              {"episodes", dataset.episodes},
              {"steps", dataset.steps},
              {"created_by", dataset.info.created_by}};
}

json ToJson(const EpisodeSummary& summary) {
  return json{{"id", summary.id},
              {"family", summary.family},
              {"seed", summary.seed},
              {"split", summary.split},
              {"instruction", summary.instruction},
              {"steps", summary.steps},
              {"final_reward", OptionalJson(summary.final_reward)}};
}

json ToJson(const EpisodeHeader& header) {
  const geometry::CameraIntrinsics& k = header.intrinsics;
  const Eigen::Quaterniond q(header.camera_in_world.linear());
  const WorkspaceBounds& w = header.workspace;
  return json{{"id", header.id},
              {"family", header.family},
              {"seed", header.seed},
              {"split", header.split},
              {"instruction", header.instruction},
              {"cell_id", header.cell_id},
              {"workspace",
               {{"x_min_m", w.x_min_m},
                {"x_max_m", w.x_max_m},
                {"y_min_m", w.y_min_m},
                {"y_max_m", w.y_max_m},
                {"z_min_m", w.z_min_m},
                {"z_max_m", w.z_max_m}}},
              {"camera",
               {{"width", k.width_px},
                {"height", k.height_px},
                {"fx_px", k.fx_px},
                {"fy_px", k.fy_px},
                {"cx_px", k.cx_px},
                {"cy_px", k.cy_px},
                {"depth_min_m", k.depth_min_m},
                {"depth_max_m", k.depth_max_m},
                {"position_m", Vector3Json(header.camera_in_world.translation())},
                {"orientation_wxyz", json::array({q.w(), q.x(), q.y(), q.z()})}}},
              {"depth_scale_m", kDepthScaleM}};
}

json ToJson(const StepRecord& record) {
  const DemoStep& step = record.step;
  json truth = json::array();
  for (const TruthObject& object : step.truth) truth.push_back(TruthJson(object));
  return json{{"index", step.index},
              {"color", ImageRefJson(record.color)},
              {"depth", ImageRefJson(record.depth)},
              {"capture_time_unix_ns", absl::ToUnixNanos(step.observation.capture_time)},
              {"subtask",
               {{"id", step.subtask.id},
                {"text", step.subtask.text},
                {"pick", ObjectRefJson(step.subtask.pick)},
                {"target", ObjectRefJson(step.subtask.target)},
                {"predecessors", step.subtask.predecessors}}},
              {"pick", PoseJson(step.pick)},
              {"place", PoseJson(step.place)},
              {"truth", truth},
              {"reward_before", OptionalJson(step.reward_before)},
              {"reward_after", OptionalJson(step.reward_after)}};
}

absl::StatusOr<DatasetRecord> ParseDataset(const json& value, absl::string_view where) {
  ASSIGN_OR_RETURN(Fields fields, Fields::Of(value, where, ""));
  ASSIGN_OR_RETURN(std::string format, fields.String("format"));
  if (format != kFormatName) {
    return fields.Error("format", absl::StrCat("\"", format, "\" is not \"", kFormatName, "\""));
  }
  ASSIGN_OR_RETURN(int64_t version, fields.Int("version", std::numeric_limits<int64_t>::min(),
                                               std::numeric_limits<int64_t>::max()));
  if (version != kFormatVersion) {
    return fields.Error("version", absl::StrCat("version ", version, " is not supported (this reader reads ",
                                                kFormatVersion, ")"));
  }
  DatasetRecord out;
  ASSIGN_OR_RETURN(std::string source, fields.String("source"));
  ASSIGN_OR_RETURN(out.info.source, ParseSource(source, fields, "source"));
  ASSIGN_OR_RETURN(out.info.split, fields.String("split"));
  RETURN_IF_ERROR(InFile(where, CheckSplit(out.info.split, "split")));
  ASSIGN_OR_RETURN(out.info.seed, fields.Uint64("seed"));
  ASSIGN_OR_RETURN(out.info.families, fields.StringList("families"));
  ASSIGN_OR_RETURN(out.episodes, fields.Int("episodes", 0, std::numeric_limits<int32_t>::max()));
  ASSIGN_OR_RETURN(out.steps, fields.Int("steps", 0, std::numeric_limits<int64_t>::max()));
  ASSIGN_OR_RETURN(out.info.created_by, fields.String("created_by"));
  return out;
}

absl::StatusOr<EpisodeSummary> ParseEpisodeSummary(const json& value, absl::string_view where) {
  ASSIGN_OR_RETURN(Fields fields, Fields::Of(value, where, ""));
  EpisodeSummary out;
  ASSIGN_OR_RETURN(out.id, fields.String("id"));
  RETURN_IF_ERROR(InFile(where, ValidateEpisodeId(out.id, "id")));
  ASSIGN_OR_RETURN(out.family, fields.String("family"));
  ASSIGN_OR_RETURN(out.seed, fields.Uint64("seed"));
  ASSIGN_OR_RETURN(out.split, fields.String("split"));
  RETURN_IF_ERROR(InFile(where, CheckSplit(out.split, "split")));
  ASSIGN_OR_RETURN(out.instruction, fields.String("instruction"));
  ASSIGN_OR_RETURN(int64_t steps, fields.Int("steps", 1, std::numeric_limits<int32_t>::max()));
  out.steps = static_cast<int>(steps);
  ASSIGN_OR_RETURN(out.final_reward, fields.OptionalNumber("final_reward"));
  RETURN_IF_ERROR(InFile(where, CheckReward(out.final_reward, "final_reward")));
  return out;
}

absl::StatusOr<EpisodeHeader> ParseEpisodeHeader(const json& value, absl::string_view where) {
  ASSIGN_OR_RETURN(Fields fields, Fields::Of(value, where, ""));
  EpisodeHeader out;
  ASSIGN_OR_RETURN(out.id, fields.String("id"));
  ASSIGN_OR_RETURN(out.family, fields.String("family"));
  ASSIGN_OR_RETURN(out.seed, fields.Uint64("seed"));
  ASSIGN_OR_RETURN(out.split, fields.String("split"));
  ASSIGN_OR_RETURN(out.instruction, fields.String("instruction"));
  ASSIGN_OR_RETURN(out.cell_id, fields.String("cell_id"));
  ASSIGN_OR_RETURN(Fields w, fields.Object("workspace"));
  ASSIGN_OR_RETURN(out.workspace.x_min_m, w.Number("x_min_m"));
  ASSIGN_OR_RETURN(out.workspace.x_max_m, w.Number("x_max_m"));
  ASSIGN_OR_RETURN(out.workspace.y_min_m, w.Number("y_min_m"));
  ASSIGN_OR_RETURN(out.workspace.y_max_m, w.Number("y_max_m"));
  ASSIGN_OR_RETURN(out.workspace.z_min_m, w.Number("z_min_m"));
  ASSIGN_OR_RETURN(out.workspace.z_max_m, w.Number("z_max_m"));
  ASSIGN_OR_RETURN(Fields c, fields.Object("camera"));
  geometry::CameraIntrinsics& k = out.intrinsics;
  ASSIGN_OR_RETURN(int64_t width, c.Int("width", 1, 1 << 16));
  ASSIGN_OR_RETURN(int64_t height, c.Int("height", 1, 1 << 16));
  k.width_px = static_cast<int>(width);
  k.height_px = static_cast<int>(height);
  ASSIGN_OR_RETURN(k.fx_px, c.Number("fx_px"));
  ASSIGN_OR_RETURN(k.fy_px, c.Number("fy_px"));
  ASSIGN_OR_RETURN(k.cx_px, c.Number("cx_px"));
  ASSIGN_OR_RETURN(k.cy_px, c.Number("cy_px"));
  ASSIGN_OR_RETURN(k.depth_min_m, c.Number("depth_min_m"));
  ASSIGN_OR_RETURN(k.depth_max_m, c.Number("depth_max_m"));
  ASSIGN_OR_RETURN(Eigen::Vector3d position, c.Vector3("position_m"));
  ASSIGN_OR_RETURN(const json* wxyz, c.Array("orientation_wxyz"));
  if (wxyz->size() != 4) return c.Error("orientation_wxyz", "expected 4 numbers w, x, y, z");
  double q[4];
  for (int i = 0; i < 4; ++i) {
    if (!(*wxyz)[i].is_number() || !std::isfinite((*wxyz)[i].get<double>())) {
      return c.Error(absl::StrCat("orientation_wxyz[", i, "]"), "expected a finite number");
    }
    q[i] = (*wxyz)[i].get<double>();
  }
  const Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
  if (std::abs(quaternion.norm() - 1.0) > 1e-6) {
    return c.Error("orientation_wxyz", absl::StrCat("not a unit quaternion (norm ", quaternion.norm(), ")"));
  }
  out.camera_in_world = Eigen::Isometry3d::Identity();
  out.camera_in_world.linear() = quaternion.normalized().toRotationMatrix();
  out.camera_in_world.translation() = position;
  ASSIGN_OR_RETURN(double depth_scale, fields.Number("depth_scale_m"));
  if (depth_scale != kDepthScaleM) {
    return fields.Error("depth_scale_m",
                        absl::StrCat(depth_scale, " is not ", kDepthScaleM, " (version 1 fixes it)"));
  }
  absl::Status valid = ValidateHeader(out, "episode");
  if (!valid.ok()) return absl::InvalidArgumentError(absl::StrCat(where, ": ", valid.message()));
  return out;
}

absl::StatusOr<StepRecord> ParseStep(const json& value, absl::string_view where) {
  ASSIGN_OR_RETURN(Fields fields, Fields::Of(value, where, ""));
  StepRecord out;
  DemoStep& step = out.step;
  ASSIGN_OR_RETURN(int64_t index, fields.Int("index", 0, std::numeric_limits<int32_t>::max()));
  step.index = static_cast<int>(index);
  ASSIGN_OR_RETURN(Fields color, fields.Object("color"));
  ASSIGN_OR_RETURN(out.color, ParseImageRef(color));
  ASSIGN_OR_RETURN(Fields depth, fields.Object("depth"));
  ASSIGN_OR_RETURN(out.depth, ParseImageRef(depth));
  ASSIGN_OR_RETURN(int64_t time_ns, fields.Int("capture_time_unix_ns", std::numeric_limits<int64_t>::min(),
                                               std::numeric_limits<int64_t>::max()));
  step.observation.capture_time = absl::FromUnixNanos(time_ns);
  ASSIGN_OR_RETURN(Fields subtask, fields.Object("subtask"));
  ASSIGN_OR_RETURN(step.subtask.id, subtask.String("id"));
  if (step.subtask.id.empty()) return subtask.Error("id", "must not be empty");
  ASSIGN_OR_RETURN(step.subtask.text, subtask.String("text"));
  ASSIGN_OR_RETURN(Fields pick_ref, subtask.Object("pick"));
  ASSIGN_OR_RETURN(step.subtask.pick, ParseObjectRef(pick_ref));
  ASSIGN_OR_RETURN(Fields target_ref, subtask.Object("target"));
  ASSIGN_OR_RETURN(step.subtask.target, ParseObjectRef(target_ref));
  ASSIGN_OR_RETURN(step.subtask.predecessors, subtask.StringList("predecessors"));
  ASSIGN_OR_RETURN(Fields pick, fields.Object("pick"));
  ASSIGN_OR_RETURN(step.pick, ParsePose(pick));
  ASSIGN_OR_RETURN(Fields place, fields.Object("place"));
  ASSIGN_OR_RETURN(step.place, ParsePose(place));
  ASSIGN_OR_RETURN(const json* truth, fields.Array("truth"));
  for (size_t i = 0; i < truth->size(); ++i) {
    ASSIGN_OR_RETURN(Fields object, Fields::Of((*truth)[i], where, absl::StrCat("truth[", i, "]")));
    ASSIGN_OR_RETURN(TruthObject parsed, ParseTruth(object));
    step.truth.push_back(std::move(parsed));
  }
  ASSIGN_OR_RETURN(step.reward_before, fields.OptionalNumber("reward_before"));
  ASSIGN_OR_RETURN(step.reward_after, fields.OptionalNumber("reward_after"));
  RETURN_IF_ERROR(InFile(where, CheckReward(step.reward_before, "reward_before")));
  RETURN_IF_ERROR(InFile(where, CheckReward(step.reward_after, "reward_after")));
  return out;
}

absl::StatusOr<json> ParseJsonText(absl::string_view text, absl::string_view where) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": not valid JSON: ", e.what()));
  }
}

}  // namespace exs2d::demos::internal

namespace exs2d::demos {

absl::string_view DemoSourceName(DemoSource source) {
  switch (source) {
    case DemoSource::kSimOracle:
      return "sim-oracle";
    case DemoSource::kKinesthetic:
      return "kinesthetic";
  }
  return "unknown";
}

}  // namespace exs2d::demos
