#include "common/demos/demo_files.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_types.h"

namespace exs2d::demos::internal {
namespace {

// Fast zlib level: the recorder writes a few hundred megabytes; level 1 is about 3x faster than the default
// for 15-25% larger files. Lossless either way.
const std::vector<int> kPngParams = {cv::IMWRITE_PNG_COMPRESSION, 1};

absl::Status WriteOnce(const std::string& path, absl::string_view bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return absl::InternalError(absl::StrCat("cannot write ", path, ": ", std::strerror(errno)));
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), file);
  const int flush_error = std::fflush(file);
  const int saved_errno = errno;
  const int close_error = std::fclose(file);
  if (written != bytes.size() || flush_error != 0 || close_error != 0) {
    return absl::InternalError(absl::StrCat("cannot write ", path, ": ", std::strerror(saved_errno)));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteFile(const std::string& path, absl::string_view bytes, bool atomic) {
  if (!atomic) return WriteOnce(path, bytes);
  const std::string temporary = path + ".tmp";
  absl::Status status = WriteOnce(temporary, bytes);
  if (!status.ok()) return status;
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    return absl::InternalError(absl::StrCat("cannot rename ", temporary, " to ", path, ": ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadFile(const std::string& path, absl::string_view name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return absl::NotFoundError(absl::StrCat(name, ": missing file"));
    return absl::DataLossError(absl::StrCat(name, ": cannot read: ", std::strerror(errno)));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat(name, ": read error"));
  return buffer.str();
}

absl::StatusOr<std::string> EncodeColorPng(const cv::Mat& rgb, absl::string_view field) {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": colour must be a non-empty CV_8UC3 RGB image"));
  }
  try {
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<uchar> bytes;
    if (!cv::imencode(".png", bgr, bytes, kPngParams)) {
      return absl::InternalError(absl::StrCat(field, ": PNG encoding failed"));
    }
    return std::string(bytes.begin(), bytes.end());
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat(field, ": PNG encoding failed: ", e.what()));
  }
}

absl::StatusOr<std::string> EncodeDepthPng(const cv::Mat& depth_m, absl::string_view field) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": depth must be a non-empty CV_32FC1 image in meters"));
  }
  cv::Mat steps(depth_m.rows, depth_m.cols, CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    uint16_t* out = steps.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float d = in[c];
      if (!std::isfinite(d) || d == 0.0f) {
        out[c] = 0;
        continue;
      }
      const double value = std::round(static_cast<double>(d) / kDepthScaleM);
      if (d < 0.0f || value > 65535.0) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": depth ", d, " m at row ", r, " column ", c,
                                                       " is outside [0, 6.5535] m (mark it 0 = invalid)"));
      }
      out[c] = static_cast<uint16_t>(value);
    }
  }
  try {
    std::vector<uchar> bytes;
    if (!cv::imencode(".png", steps, bytes, kPngParams)) {
      return absl::InternalError(absl::StrCat(field, ": PNG encoding failed"));
    }
    return std::string(bytes.begin(), bytes.end());
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat(field, ": PNG encoding failed: ", e.what()));
  }
}

namespace {

absl::StatusOr<cv::Mat> DecodePng(absl::string_view bytes, absl::string_view name, int expected_type,
                                  absl::string_view expected) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0) {
    return absl::DataLossError(absl::StrCat(name, ": not a PNG file"));
  }
  cv::Mat image;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    image = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return absl::DataLossError(absl::StrCat(name, ": PNG does not decode: ", e.what()));
  }
  if (image.empty()) return absl::DataLossError(absl::StrCat(name, ": PNG does not decode (truncated or corrupt)"));
  if (image.type() != expected_type) {
    return absl::DataLossError(absl::StrCat(name, ": expected ", expected, ", got OpenCV type ", image.type()));
  }
  return image;
}

}  // namespace

absl::StatusOr<cv::Mat> DecodeColorPng(absl::string_view bytes, absl::string_view name) {
  absl::StatusOr<cv::Mat> bgr = DecodePng(bytes, name, CV_8UC3, "an 8-bit 3-channel PNG");
  if (!bgr.ok()) return bgr.status();
  cv::Mat rgb;
  cv::cvtColor(*bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

absl::StatusOr<cv::Mat> DecodeDepthPng(absl::string_view bytes, absl::string_view name) {
  absl::StatusOr<cv::Mat> steps = DecodePng(bytes, name, CV_16UC1, "a 16-bit 1-channel PNG");
  if (!steps.ok()) return steps.status();
  cv::Mat depth(steps->rows, steps->cols, CV_32FC1);
  for (int r = 0; r < steps->rows; ++r) {
    const uint16_t* in = steps->ptr<uint16_t>(r);
    float* out = depth.ptr<float>(r);
    for (int c = 0; c < steps->cols; ++c) out[c] = static_cast<float>(in[c] * kDepthScaleM);
  }
  return depth;
}

}  // namespace exs2d::demos::internal
