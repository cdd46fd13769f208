#include "common/image/image_codec.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d {
namespace {

// Raw layouts are defined little-endian; the copies below are plain memcpy.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "raw image layouts assume a little-endian host");

constexpr double kMaxDepthU16M = 65.535;

struct Size2 {
  int64_t width = 0;
  int64_t height = 0;
};

uint32_t ReadBigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

uint16_t ReadBigEndian16(const unsigned char* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// Size from the PNG IHDR chunk, read before decoding so that a small file cannot claim a huge image.
absl::StatusOr<Size2> PeekPngSize(const std::string& data) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  if (data.size() < 24 || std::memcmp(bytes, kSignature, 8) != 0 || std::memcmp(bytes + 12, "IHDR", 4) != 0) {
    return absl::InvalidArgumentError("image.data: not a PNG file (bad signature or IHDR)");
  }
  return Size2{ReadBigEndian32(bytes + 16), ReadBigEndian32(bytes + 20)};
}

// Size from the first JPEG start-of-frame segment.
absl::StatusOr<Size2> PeekJpegSize(const std::string& data) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::size_t n = data.size();
  if (n < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) {
    return absl::InvalidArgumentError("image.data: not a JPEG file (no SOI marker)");
  }
  std::size_t pos = 2;
  while (pos + 1 < n) {
    if (bytes[pos] != 0xFF) return absl::InvalidArgumentError("image.data: corrupt JPEG (bad marker)");
    while (pos < n && bytes[pos] == 0xFF) ++pos;  // fill bytes
    if (pos >= n) break;
    const unsigned char marker = bytes[pos++];
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) break;  // end of image / start of scan before any frame header
    if (pos + 2 > n) break;
    const uint16_t length = ReadBigEndian16(bytes + pos);
    if (length < 2 || pos + length > n) break;
    const bool is_sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (is_sof) {
      if (length < 7) break;
      return Size2{ReadBigEndian16(bytes + pos + 5), ReadBigEndian16(bytes + pos + 3)};
    }
    pos += length;
  }
  return absl::InvalidArgumentError("image.data: corrupt JPEG (no frame header)");
}

absl::Status CheckDeclaredSize(const EncodedImage& image, const ImageLimits& limits) {
  if (image.width <= 0 || image.height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.width/height: must be positive, got ", image.width, "x", image.height));
  }
  const int64_t pixels = int64_t{image.width} * image.height;
  if (pixels > limits.max_pixels) {
    return absl::InvalidArgumentError(absl::StrCat("image.width/height: ", image.width, "x", image.height,
                                                   " exceeds the limit of ", limits.max_pixels, " pixels"));
  }
  if (static_cast<int64_t>(image.data.size()) > limits.max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.data: ", image.data.size(), " bytes exceeds the limit of ", limits.max_bytes));
  }
  return absl::OkStatus();
}

absl::Status CheckRawSize(const EncodedImage& image, int bytes_per_pixel) {
  const int64_t expected = int64_t{image.width} * image.height * bytes_per_pixel;
  if (static_cast<int64_t>(image.data.size()) != expected) {
    return absl::InvalidArgumentError(absl::StrCat("image.data: ", ImageEncodingName(image.encoding), " ",
                                                   image.width, "x", image.height, " needs ", expected,
                                                   " bytes, got ", image.data.size()));
  }
  return absl::OkStatus();
}

// Decodes PNG/JPEG bytes with IMREAD_UNCHANGED after checking that the file's own size matches the header.
absl::StatusOr<cv::Mat> DecodeCompressed(const EncodedImage& image) {
  absl::StatusOr<Size2> peeked =
      image.encoding == ImageEncoding::kPng ? PeekPngSize(image.data) : PeekJpegSize(image.data);
  if (!peeked.ok()) return peeked.status();
  if (peeked->width != image.width || peeked->height != image.height) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.width/height: declared ", image.width, "x", image.height, " but the ",
                     ImageEncodingName(image.encoding), " data is ", peeked->width, "x", peeked->height));
  }
  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(image.data.size()), CV_8UC1,
                         const_cast<char*>(image.data.data()));
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.data: corrupt ", ImageEncodingName(image.encoding), ": ", e.what()));
  }
  if (decoded.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.data: corrupt ", ImageEncodingName(image.encoding)));
  }
  if (decoded.cols != image.width || decoded.rows != image.height) {
    return absl::InvalidArgumentError(absl::StrCat("image.width/height: declared ", image.width, "x",
                                                   image.height, " but decoded ", decoded.cols, "x",
                                                   decoded.rows));
  }
  return decoded;
}

absl::Status CheckMat(const cv::Mat& mat, int expected_type, absl::string_view what,
                      const ImageLimits& limits) {
  if (mat.empty()) return absl::InvalidArgumentError(absl::StrCat(what, ": empty image"));
  if (mat.dims != 2) return absl::InvalidArgumentError(absl::StrCat(what, ": expected a 2-D image"));
  if (mat.type() != expected_type) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, ": expected ", CV_MAT_CN(expected_type), " channel(s) of depth ", CV_MAT_DEPTH(expected_type),
        ", got ", mat.channels(), " channel(s) of depth ", mat.depth()));
  }
  if (int64_t{mat.cols} * mat.rows > limits.max_pixels) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": ", mat.cols, "x", mat.rows,
                                                   " exceeds the limit of ", limits.max_pixels, " pixels"));
  }
  return absl::OkStatus();
}

// Copies a (possibly non-continuous) Mat row by row into contiguous bytes.
std::string PackRows(const cv::Mat& mat) {
  const std::size_t row_bytes = mat.cols * mat.elemSize();
  std::string out(row_bytes * mat.rows, '\0');
  for (int r = 0; r < mat.rows; ++r) std::memcpy(&out[r * row_bytes], mat.ptr(r), row_bytes);
  return out;
}

absl::StatusOr<EncodedImage> Finish(const cv::Mat& mat, ImageEncoding encoding, std::string data,
                                    const ImageLimits& limits) {
  if (static_cast<int64_t>(data.size()) > limits.max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.data: encoded ", data.size(), " bytes exceeds the limit of ", limits.max_bytes));
  }
  EncodedImage image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.encoding = encoding;
  image.data = std::move(data);
  return image;
}

absl::StatusOr<std::string> Compress(const cv::Mat& mat, const char* extension,
                                     const std::vector<int>& params) {
  std::vector<uchar> buffer;
  try {
    if (!cv::imencode(extension, mat, buffer, params)) {
      return absl::InternalError(absl::StrCat("image: OpenCV could not encode ", extension));
    }
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("image: cannot encode ", extension, ": ", e.what()));
  }
  return std::string(buffer.begin(), buffer.end());
}

}  // namespace

absl::string_view ImageEncodingName(ImageEncoding encoding) {
  switch (encoding) {
    case ImageEncoding::kPng:
      return "PNG";
    case ImageEncoding::kJpeg:
      return "JPEG";
    case ImageEncoding::kRawRgb8:
      return "RAW_RGB8";
    case ImageEncoding::kRawDepthF32:
      return "RAW_DEPTH_F32";
    case ImageEncoding::kRawDepthU16Mm:
      return "RAW_DEPTH_U16_MM";
  }
  return "UNKNOWN";
}

absl::StatusOr<cv::Mat> DecodeColorImage(const EncodedImage& image, const ImageLimits& limits) {
  RETURN_IF_ERROR(CheckDeclaredSize(image, limits));
  switch (image.encoding) {
    case ImageEncoding::kRawRgb8: {
      RETURN_IF_ERROR(CheckRawSize(image, 3));
      cv::Mat rgb(image.height, image.width, CV_8UC3);
      std::memcpy(rgb.data, image.data.data(), image.data.size());
      return rgb;
    }
    case ImageEncoding::kPng:
    case ImageEncoding::kJpeg: {
      ASSIGN_OR_RETURN(cv::Mat decoded, DecodeCompressed(image));
      if (decoded.depth() != CV_8U || (decoded.channels() != 3 && decoded.channels() != 4)) {
        return absl::InvalidArgumentError(
            absl::StrCat("image.data: a color ", ImageEncodingName(image.encoding),
                         " must be 8-bit with 3 (RGB) or 4 (RGBA) channels, got ", decoded.channels(),
                         " channel(s) of ", decoded.elemSize1() * 8, " bits"));
      }
      cv::Mat rgb;
      try {
        cv::cvtColor(decoded, rgb, decoded.channels() == 4 ? cv::COLOR_BGRA2RGB : cv::COLOR_BGR2RGB);
      } catch (const cv::Exception& e) {
        return absl::InvalidArgumentError(absl::StrCat("image.data: ", e.what()));
      }
      return rgb;
    }
    case ImageEncoding::kRawDepthF32:
    case ImageEncoding::kRawDepthU16Mm:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("image.encoding: ", ImageEncodingName(image.encoding), " is not a color encoding"));
}

absl::StatusOr<cv::Mat> DecodeDepthImage(const EncodedImage& image, const ImageLimits& limits) {
  RETURN_IF_ERROR(CheckDeclaredSize(image, limits));
  switch (image.encoding) {
    case ImageEncoding::kRawDepthF32: {
      RETURN_IF_ERROR(CheckRawSize(image, 4));
      cv::Mat depth(image.height, image.width, CV_32FC1);
      std::memcpy(depth.data, image.data.data(), image.data.size());
      return depth;
    }
    case ImageEncoding::kRawDepthU16Mm: {
      RETURN_IF_ERROR(CheckRawSize(image, 2));
      cv::Mat millimetres(image.height, image.width, CV_16UC1);
      std::memcpy(millimetres.data, image.data.data(), image.data.size());
      cv::Mat depth;
      millimetres.convertTo(depth, CV_32FC1, 0.001);
      return depth;
    }
    case ImageEncoding::kPng: {
      ASSIGN_OR_RETURN(cv::Mat decoded, DecodeCompressed(image));
      if (decoded.type() != CV_16UC1) {
        return absl::InvalidArgumentError(
            absl::StrCat("image.data: a depth PNG must be 16-bit grayscale (millimetres), got ",
                         decoded.channels(), " channel(s) of ", decoded.elemSize1() * 8, " bits"));
      }
      cv::Mat depth;
      decoded.convertTo(depth, CV_32FC1, 0.001);
      return depth;
    }
    case ImageEncoding::kJpeg:
    case ImageEncoding::kRawRgb8:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("image.encoding: ", ImageEncodingName(image.encoding), " is not a depth encoding"));
}

absl::StatusOr<EncodedImage> EncodeColorImage(const cv::Mat& rgb, ImageEncoding encoding, int jpeg_quality,
                                              const ImageLimits& limits) {
  RETURN_IF_ERROR(CheckMat(rgb, CV_8UC3, "color image", limits));
  switch (encoding) {
    case ImageEncoding::kRawRgb8:
      return Finish(rgb, encoding, PackRows(rgb), limits);
    case ImageEncoding::kPng:
    case ImageEncoding::kJpeg: {
      if (encoding == ImageEncoding::kJpeg && (jpeg_quality < 1 || jpeg_quality > 100)) {
        return absl::InvalidArgumentError(
            absl::StrCat("jpeg_quality: expected an integer in [1, 100], got ", jpeg_quality));
      }
      cv::Mat bgr;
      try {
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      } catch (const cv::Exception& e) {
        return absl::InvalidArgumentError(absl::StrCat("color image: ", e.what()));
      }
      // PNG level 1: fast; docs/architecture.md §3 notes PNG already costs ~25 ms per noisy 640x480 frame at default.
      const std::vector<int> params = encoding == ImageEncoding::kJpeg
                                          ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality}
                                          : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 1};
      ASSIGN_OR_RETURN(std::string data,
                       Compress(bgr, encoding == ImageEncoding::kJpeg ? ".jpg" : ".png", params));
      return Finish(rgb, encoding, std::move(data), limits);
    }
    case ImageEncoding::kRawDepthF32:
    case ImageEncoding::kRawDepthU16Mm:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("encoding: ", ImageEncodingName(encoding), " is not a color encoding"));
}

absl::StatusOr<EncodedImage> EncodeDepthImage(const cv::Mat& depth_m, ImageEncoding encoding,
                                              const ImageLimits& limits) {
  RETURN_IF_ERROR(CheckMat(depth_m, CV_32FC1, "depth image", limits));
  if (encoding == ImageEncoding::kRawDepthF32) return Finish(depth_m, encoding, PackRows(depth_m), limits);
  if (encoding != ImageEncoding::kRawDepthU16Mm && encoding != ImageEncoding::kPng) {
    return absl::InvalidArgumentError(
        absl::StrCat("encoding: ", ImageEncodingName(encoding), " is not a depth encoding"));
  }
  cv::Mat millimetres(depth_m.rows, depth_m.cols, CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* in = depth_m.ptr<float>(r);
    uint16_t* out = millimetres.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float value = in[c];
      if (!std::isfinite(value)) {
        out[c] = 0;
        continue;
      }
      if (value < 0.0f || value > kMaxDepthU16M) {
        return absl::InvalidArgumentError(absl::StrCat("depth image: pixel (", c, ", ", r, ") is ", value,
                                                       " m, outside [0, 65.535] m of ",
                                                       ImageEncodingName(encoding), " millimetres"));
      }
      out[c] = static_cast<uint16_t>(std::lround(value * 1000.0f));
    }
  }
  if (encoding == ImageEncoding::kRawDepthU16Mm) {
    return Finish(depth_m, encoding, PackRows(millimetres), limits);
  }
  ASSIGN_OR_RETURN(std::string data, Compress(millimetres, ".png", {cv::IMWRITE_PNG_COMPRESSION, 1}));
  return Finish(depth_m, encoding, std::move(data), limits);
}

}  // namespace exs2d
