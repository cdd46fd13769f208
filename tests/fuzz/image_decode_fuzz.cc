// libFuzzer target: image bytes as a client or a camera may send them. Bytes 0-4 give the encoding, width and
// height (up to 255 x 255, so raw sizes can match); the rest is the data, decoded as color and as depth with
// small limits. Checks: no crash, no cv::Exception escapes, a decoded image has the declared size.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/image/image_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  exs2d::EncodedImage image;
  image.encoding = static_cast<exs2d::ImageEncoding>(data[0] % 5);
  image.width = data[1];
  image.height = data[2];
  image.data.assign(reinterpret_cast<const char*>(data + 3), size - 3);
  exs2d::ImageLimits limits;
  limits.max_pixels = 1 << 20;
  limits.max_bytes = 1 << 22;
  absl::StatusOr<cv::Mat> color = exs2d::DecodeColorImage(image, limits);
  if (color.ok() && (color->cols != image.width || color->rows != image.height)) std::abort();
  absl::StatusOr<cv::Mat> depth = exs2d::DecodeDepthImage(image, limits);
  if (depth.ok() && (depth->cols != image.width || depth->rows != image.height)) std::abort();
  return 0;
}
