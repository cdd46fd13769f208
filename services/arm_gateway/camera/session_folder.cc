#include "services/arm_gateway/camera/session_folder.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status/status_macros.h"
#include "yaml-cpp/yaml.h"

namespace exs2d::arm_gateway::camera {
namespace {

namespace fs = std::filesystem;

absl::Status Malformed(const std::string& folder, absl::string_view key, absl::string_view reason) {
  return absl::InvalidArgumentError(absl::StrCat(folder, "/session.yaml: ", key, ": ", reason));
}

template <typename T>
absl::StatusOr<T> Get(const YAML::Node& node, const std::string& folder, const std::string& key) {
  const YAML::Node value = node[key];
  if (!value.IsDefined() || !value.IsScalar()) return Malformed(folder, key, "missing");
  T out{};
  if (!YAML::convert<T>::decode(value, out)) return Malformed(folder, key, absl::StrCat("bad value '", value.Scalar(), "'"));
  return out;
}

}  // namespace

absl::StatusOr<Session> LoadSession(const std::string& folder) {
  const std::string index_path = (fs::path(folder) / "session.yaml").string();
  if (!fs::exists(index_path)) {
    return absl::NotFoundError(absl::StrCat("replay session ", folder, ": no session.yaml"));
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(index_path);
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(index_path, ": ", e.what()));
  }
  if (!root.IsMap()) return Malformed(folder, "session", "expected a mapping");
  Session session;
  session.folder = folder;
  ASSIGN_OR_RETURN(std::string format, Get<std::string>(root, folder, "format"));
  if (format != kSessionFormat) {
    return Malformed(folder, "format", absl::StrCat("expected ", kSessionFormat, ", got '", format, "'"));
  }
  geometry::CameraIntrinsics& k = session.intrinsics;
  ASSIGN_OR_RETURN(k.width_px, Get<int>(root, folder, "width_px"));
  ASSIGN_OR_RETURN(k.height_px, Get<int>(root, folder, "height_px"));
  ASSIGN_OR_RETURN(k.fx_px, Get<double>(root, folder, "fx_px"));
  ASSIGN_OR_RETURN(k.fy_px, Get<double>(root, folder, "fy_px"));
  ASSIGN_OR_RETURN(k.cx_px, Get<double>(root, folder, "cx_px"));
  ASSIGN_OR_RETURN(k.cy_px, Get<double>(root, folder, "cy_px"));
  if (k.width_px <= 0 || k.height_px <= 0) return Malformed(folder, "width_px", "sizes must be > 0");
  if (!(k.fx_px > 0.0) || !(k.fy_px > 0.0)) return Malformed(folder, "fx_px", "focal lengths must be > 0");
  const YAML::Node range = root["depth_range_m"];
  if (!range.IsSequence() || range.size() != 2) return Malformed(folder, "depth_range_m", "expected [min, max]");
  k.depth_min_m = range[0].as<double>(0.0);
  k.depth_max_m = range[1].as<double>(0.0);
  ASSIGN_OR_RETURN(session.depth_scale_m, Get<double>(root, folder, "depth_scale_m"));
  if (!(session.depth_scale_m > 0.0)) return Malformed(folder, "depth_scale_m", "must be > 0");
  const YAML::Node frames = root["frames"];
  if (!frames.IsSequence()) return Malformed(folder, "frames", "expected a list");
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string key = absl::StrCat("frames[", i, "]");
    SessionFrameEntry entry;
    ASSIGN_OR_RETURN(entry.color_file, Get<std::string>(frames[i], folder, "color"));
    ASSIGN_OR_RETURN(entry.depth_file, Get<std::string>(frames[i], folder, "depth"));
    ASSIGN_OR_RETURN(int64_t ns, Get<int64_t>(frames[i], folder, "time_unix_ns"));
    entry.exposure_time = absl::FromUnixNanos(ns);
    for (const std::string* file : {&entry.color_file, &entry.depth_file}) {
      if (!fs::exists(fs::path(folder) / *file)) {
        return absl::NotFoundError(absl::StrCat("replay session ", folder, ": ", key, " names ", *file,
                                                ", which does not exist"));
      }
    }
    session.frames.push_back(std::move(entry));
  }
  return session;
}

absl::StatusOr<CapturedFrame> LoadSessionFrame(const Session& session, size_t index) {
  if (index >= session.frames.size()) {
    return absl::OutOfRangeError(absl::StrCat("replay session ", session.folder, ": no frame ", index));
  }
  const SessionFrameEntry& entry = session.frames[index];
  const std::string color_path = (fs::path(session.folder) / entry.color_file).string();
  const std::string depth_path = (fs::path(session.folder) / entry.depth_file).string();
  cv::Mat color_bgr, depth_raw;
  try {
    color_bgr = cv::imread(color_path, cv::IMREAD_COLOR);
    depth_raw = cv::imread(depth_path, cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    return absl::DataLossError(absl::StrCat("replay session ", session.folder, ": ", e.what()));
  }
  const geometry::CameraIntrinsics& k = session.intrinsics;
  if (color_bgr.empty() || color_bgr.cols != k.width_px || color_bgr.rows != k.height_px) {
    return absl::DataLossError(
        absl::StrCat(color_path, ": unreadable or not ", k.width_px, "x", k.height_px));
  }
  if (depth_raw.empty() || depth_raw.type() != CV_16UC1 || depth_raw.cols != k.width_px ||
      depth_raw.rows != k.height_px) {
    return absl::DataLossError(absl::StrCat(depth_path, ": unreadable or not a 16-bit ", k.width_px, "x",
                                            k.height_px, " depth PNG"));
  }
  CapturedFrame frame;
  cv::cvtColor(color_bgr, frame.color_rgb8, cv::COLOR_BGR2RGB);
  depth_raw.convertTo(frame.depth_m, CV_32FC1, session.depth_scale_m);
  frame.intrinsics = k;
  frame.capture_time = entry.exposure_time;
  return frame;
}

absl::StatusOr<std::unique_ptr<SessionWriter>> SessionWriter::Create(const std::string& folder,
                                                                     double depth_scale_m) {
  if (!(depth_scale_m > 0.0)) return absl::InvalidArgumentError("depth_scale_m: must be > 0");
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) return absl::InternalError(absl::StrCat("record folder ", folder, ": ", error.message()));
  if (fs::exists(fs::path(folder) / "session.yaml")) {
    return absl::FailedPreconditionError(
        absl::StrCat("record folder ", folder, " already holds a session (session.yaml); pick a new folder"));
  }
  Session session;
  session.folder = folder;
  session.depth_scale_m = depth_scale_m;
  return std::unique_ptr<SessionWriter>(new SessionWriter(std::move(session)));
}

absl::Status SessionWriter::Append(const CapturedFrame& frame) {
  if (frame.color_rgb8.type() != CV_8UC3 || frame.depth_m.type() != CV_32FC1 ||
      frame.color_rgb8.size() != frame.depth_m.size()) {
    return absl::InvalidArgumentError("record: a frame needs CV_8UC3 colour and CV_32FC1 depth of one size");
  }
  if (session_.frames.empty()) {
    session_.intrinsics = frame.intrinsics;
  } else if (frame.color_rgb8.cols != session_.intrinsics.width_px ||
             frame.color_rgb8.rows != session_.intrinsics.height_px) {
    return absl::InvalidArgumentError(
        absl::StrCat("record: frame is ", frame.color_rgb8.cols, "x", frame.color_rgb8.rows,
                     ", the session is ", session_.intrinsics.width_px, "x", session_.intrinsics.height_px));
  }
  const size_t index = session_.frames.size();
  SessionFrameEntry entry;
  entry.color_file = absl::StrFormat("color_%06d.png", index);
  entry.depth_file = absl::StrFormat("depth_%06d.png", index);
  entry.exposure_time = frame.capture_time;
  cv::Mat color_bgr;
  cv::cvtColor(frame.color_rgb8, color_bgr, cv::COLOR_RGB2BGR);
  cv::Mat depth_units(frame.depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_units.rows; ++v) {
    const float* in = frame.depth_m.ptr<float>(v);
    uint16_t* out = depth_units.ptr<uint16_t>(v);
    for (int u = 0; u < depth_units.cols; ++u) {
      const double units = std::isfinite(in[u]) && in[u] > 0.0f ? std::round(in[u] / session_.depth_scale_m) : 0.0;
      out[u] = units > 65535.0 ? 0 : static_cast<uint16_t>(units);
    }
  }
  const std::string color_path = (fs::path(session_.folder) / entry.color_file).string();
  const std::string depth_path = (fs::path(session_.folder) / entry.depth_file).string();
  try {
    if (!cv::imwrite(color_path, color_bgr)) return absl::InternalError(absl::StrCat(color_path, ": cannot write"));
    if (!cv::imwrite(depth_path, depth_units)) return absl::InternalError(absl::StrCat(depth_path, ": cannot write"));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("record folder ", session_.folder, ": ", e.what()));
  }
  session_.frames.push_back(std::move(entry));
  return WriteIndex();
}

absl::Status SessionWriter::WriteIndex() {
  const geometry::CameraIntrinsics& k = session_.intrinsics;
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kSessionFormat;
  out << YAML::Key << "width_px" << YAML::Value << k.width_px;
  out << YAML::Key << "height_px" << YAML::Value << k.height_px;
  out << YAML::Key << "fx_px" << YAML::Value << k.fx_px;
  out << YAML::Key << "fy_px" << YAML::Value << k.fy_px;
  out << YAML::Key << "cx_px" << YAML::Value << k.cx_px;
  out << YAML::Key << "cy_px" << YAML::Value << k.cy_px;
  out << YAML::Key << "depth_range_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << k.depth_min_m << k.depth_max_m
      << YAML::EndSeq;
  out << YAML::Key << "depth_scale_m" << YAML::Value << session_.depth_scale_m;
  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const SessionFrameEntry& entry : session_.frames) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "color" << YAML::Value << entry.color_file << YAML::Key
        << "depth" << YAML::Value << entry.depth_file << YAML::Key << "time_unix_ns" << YAML::Value
        << absl::ToUnixNanos(entry.exposure_time) << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  const fs::path final_path = fs::path(session_.folder) / "session.yaml";
  const fs::path temp_path = fs::path(session_.folder) / "session.yaml.tmp";
  {
    std::ofstream file(temp_path);
    file << out.c_str() << "\n";
    if (!file) return absl::InternalError(absl::StrCat(temp_path.string(), ": cannot write"));
  }
  std::error_code error;
  fs::rename(temp_path, final_path, error);
  if (error) return absl::InternalError(absl::StrCat(final_path.string(), ": ", error.message()));
  return absl::OkStatus();
}

}  // namespace exs2d::arm_gateway::camera
