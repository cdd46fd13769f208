#include "services/subtask_generator/backends/vlm/image_data_url.h"

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace exs2d::subtask {
namespace {

// Width and height from the first start-of-frame marker of a JPEG file.
absl::Status CheckJpegSize(const std::string& data, int width, int height) {
  const auto byte = [&](size_t i) { return static_cast<uint8_t>(data[i]); };
  if (data.size() < 4 || byte(0) != 0xFF || byte(1) != 0xD8) {
    return absl::InvalidArgumentError("image.data is not a JPEG file (no SOI marker)");
  }
  size_t i = 2;
  while (i + 4 <= data.size()) {
    if (byte(i) != 0xFF) return absl::InvalidArgumentError("image.data: corrupt JPEG marker sequence");
    const uint8_t marker = byte(i + 1);
    if (marker == 0xFF) {
      ++i;
      continue;
    }
    const size_t length = (static_cast<size_t>(byte(i + 2)) << 8) | byte(i + 3);
    const bool start_of_frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (start_of_frame) {
      if (i + 9 > data.size()) break;
      const int jpeg_height = (byte(i + 5) << 8) | byte(i + 6);
      const int jpeg_width = (byte(i + 7) << 8) | byte(i + 8);
      if (jpeg_width != width || jpeg_height != height) {
        return absl::InvalidArgumentError(absl::StrCat("image is ", width, "x", height, " but its JPEG data is ",
                                                       jpeg_width, "x", jpeg_height));
      }
      return absl::OkStatus();
    }
    if (length < 2) return absl::InvalidArgumentError("image.data: corrupt JPEG segment length");
    i += 2 + length;
  }
  return absl::InvalidArgumentError("image.data: JPEG has no frame header");
}

// PNG or RAW_RGB8 -> JPEG bytes. The channel swap is a plain loop, not cv::cvtColor: cvtColor runs on
// OpenCV's thread pool, whose spinning workers cost several milliseconds on a busy 2-core host for a
// 640x480 frame (the swap alone takes ~0.3 ms).
absl::StatusOr<std::string> ReencodeAsJpeg(const EncodedImage& image, int jpeg_quality) {
  try {
    cv::Mat bgr;
    if (image.encoding == ImageEncoding::kPng) {
      const cv::Mat bytes(1, static_cast<int>(image.data.size()), CV_8UC1,
                          const_cast<char*>(image.data.data()));
      bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (bgr.empty()) return absl::InvalidArgumentError("image.data is not a decodable PNG file");
      if (bgr.cols != image.width || bgr.rows != image.height) {
        return absl::InvalidArgumentError(absl::StrCat("image is ", image.width, "x", image.height,
                                                       " but its PNG data is ", bgr.cols, "x", bgr.rows));
      }
    } else {
      const size_t expected = static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3;
      if (image.data.size() != expected) {
        return absl::InvalidArgumentError(absl::StrCat("image.data holds ", image.data.size(), " bytes; RAW_RGB8 ",
                                                       image.width, "x", image.height, " needs ", expected));
      }
      bgr.create(image.height, image.width, CV_8UC3);
      const auto* in = reinterpret_cast<const uint8_t*>(image.data.data());
      uint8_t* out = bgr.ptr<uint8_t>(0);
      for (size_t i = 0; i < expected; i += 3) {
        out[i] = in[i + 2];
        out[i + 1] = in[i + 1];
        out[i + 2] = in[i];
      }
    }
    std::vector<uchar> buffer;
    if (!cv::imencode(".jpg", bgr, buffer, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality})) {
      return absl::InternalError("image: OpenCV could not encode JPEG");
    }
    return std::string(buffer.begin(), buffer.end());
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("image: ", e.what()));
  }
}

}  // namespace

absl::StatusOr<std::string> JpegDataUrl(const EncodedImage& image, int jpeg_quality) {
  // Bounded like common/image's ImageLimits, so a hostile header cannot make us allocate gigabytes.
  constexpr int64_t kMaxPixels = int64_t{8192} * 8192;
  if (image.width > 0 && image.height > 0 && int64_t{image.width} * image.height > kMaxPixels) {
    return absl::InvalidArgumentError(absl::StrCat("image is ", image.width, "x", image.height, ", over the limit"));
  }
  if (image.width <= 0 || image.height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("image.width and image.height must be positive, got ", image.width, "x", image.height));
  }
  std::string encoded;
  if (image.encoding == ImageEncoding::kJpeg) {
    if (absl::Status size = CheckJpegSize(image.data, image.width, image.height); !size.ok()) return size;
    absl::Base64Escape(image.data, &encoded);
  } else if (image.encoding == ImageEncoding::kPng || image.encoding == ImageEncoding::kRawRgb8) {
    auto jpeg = ReencodeAsJpeg(image, jpeg_quality);
    if (!jpeg.ok()) return jpeg.status();
    absl::Base64Escape(*jpeg, &encoded);
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("image.encoding ", ImageEncodingName(image.encoding), " is not a colour encoding"));
  }
  return absl::StrCat("data:image/jpeg;base64,", encoded);
}

}  // namespace exs2d::subtask
