// The wire form of an image, as the proto `Image` message carries it (docs/architecture.md §3), without the proto:
// {width, height, encoding, data}. The gRPC adapters copy the proto fields into this struct and back.
//
// Data layout per encoding:
//   kPng            PNG file bytes. Color: 8-bit RGB or RGBA. Depth: 16-bit grayscale in millimetres.
//   kJpeg           JPEG file bytes, 8-bit color (color only: lossy depth is not allowed).
//   kRawRgb8        width*height*3 bytes, row-major, R G B, no row padding.
//   kRawDepthF32    width*height little-endian IEEE-754 float32, meters, row-major; 0 = no reading.
//   kRawDepthU16Mm  width*height little-endian uint16, millimetres, row-major; 0 = no reading.
#ifndef EXS2D_COMMON_IMAGE_ENCODED_IMAGE_H_
#define EXS2D_COMMON_IMAGE_ENCODED_IMAGE_H_

#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace exs2d {

enum class ImageEncoding {
  kPng,
  kJpeg,
  kRawRgb8,
  kRawDepthF32,
  kRawDepthU16Mm,
};

// "PNG", "JPEG", "RAW_RGB8", "RAW_DEPTH_F32", "RAW_DEPTH_U16_MM" (the proto enum's value names, unprefixed).
absl::string_view ImageEncodingName(ImageEncoding encoding);

struct EncodedImage {
  int width = 0;   // pixels
  int height = 0;  // pixels
  ImageEncoding encoding = ImageEncoding::kRawRgb8;
  std::string data;
};

// Bounds that every decode and encode enforces before allocating: a hostile or corrupt message must not make
// a service allocate gigabytes.
struct ImageLimits {
  int64_t max_pixels = int64_t{8192} * 8192;
  int64_t max_bytes = int64_t{256} * 1024 * 1024;
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_IMAGE_ENCODED_IMAGE_H_
