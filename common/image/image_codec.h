// Encoding and decoding of EncodedImage (encoded_image.h) with OpenCV. Decoded images are cv::Mat:
//   color  CV_8UC3 in R, G, B channel order (not OpenCV's usual BGR: the wire and the models are RGB)
//   depth  CV_32FC1 in meters, 0 = no reading
//
// Every function returns INVALID_ARGUMENT (naming the image field at fault) for: width/height not positive
// or over ImageLimits, data over the byte limit, PNG/JPEG data that is corrupt or whose own size differs
// from width/height, raw data whose size is not width*height*bytes-per-pixel, an encoding that does not fit
// the call (JPEG depth, raw depth as color...), a cv::Mat of the wrong type or channel count, a JPEG quality
// outside [1, 100], and depth not representable in the chosen encoding (negative, or over 65.535 m in
// millimetres). NaN and infinite depths mean "no reading" and are written as 0. No exception escapes:
// cv::Exception is caught here.
//
// Thread-safety: pure functions, safe to call concurrently.
#ifndef EXS2D_COMMON_IMAGE_IMAGE_CODEC_H_
#define EXS2D_COMMON_IMAGE_IMAGE_CODEC_H_

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "common/image/encoded_image.h"

namespace exs2d {

// kPng, kJpeg or kRawRgb8 -> CV_8UC3 RGB. A PNG with alpha has the alpha dropped.
absl::StatusOr<cv::Mat> DecodeColorImage(const EncodedImage& image, const ImageLimits& limits = {});

// kRawDepthF32, kRawDepthU16Mm or 16-bit kPng (millimetres) -> CV_32FC1 meters.
absl::StatusOr<cv::Mat> DecodeDepthImage(const EncodedImage& image, const ImageLimits& limits = {});

// CV_8UC3 RGB -> kPng, kJpeg (with `jpeg_quality` in [1, 100]) or kRawRgb8.
absl::StatusOr<EncodedImage> EncodeColorImage(const cv::Mat& rgb, ImageEncoding encoding,
                                              int jpeg_quality = 90, const ImageLimits& limits = {});

// CV_32FC1 meters -> kRawDepthF32, kRawDepthU16Mm (rounded to the nearest millimetre) or kPng (16-bit mm).
absl::StatusOr<EncodedImage> EncodeDepthImage(const cv::Mat& depth_m, ImageEncoding encoding,
                                              const ImageLimits& limits = {});

}  // namespace exs2d

#endif  // EXS2D_COMMON_IMAGE_IMAGE_CODEC_H_
