#include "common/observation/proto_observation.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/geometry/proto_geometry.h"
#include "common/image/image_codec.h"
#include "common/status/status_macros.h"
#include "google/protobuf/util/time_util.h"

namespace exs2d::observation {
namespace {

using google::protobuf::util::TimeUtil;

EncodedImage FromProtoImage(const common::v1::Image& image, ImageEncoding encoding) {
  EncodedImage out;
  out.width = static_cast<int>(image.width());
  out.height = static_cast<int>(image.height());
  out.encoding = encoding;
  out.data = image.data();
  return out;
}

common::v1::Image ToProtoImage(const EncodedImage& image) {
  common::v1::Image out;
  out.set_width(static_cast<uint32_t>(image.width));
  out.set_height(static_cast<uint32_t>(image.height));
  out.set_encoding(ToProto(image.encoding));
  out.set_data(image.data);
  return out;
}

absl::Status Prefix(absl::string_view field, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(field, ": ", status.message()));
}

absl::StatusOr<geometry::CameraIntrinsics> CheckIntrinsics(const common::v1::CameraIntrinsics& in,
                                                           absl::string_view field) {
  geometry::CameraIntrinsics out{static_cast<int>(in.width()),
                                 static_cast<int>(in.height()),
                                 in.fx_px(),
                                 in.fy_px(),
                                 in.cx_px(),
                                 in.cy_px(),
                                 in.depth_min_m(),
                                 in.depth_max_m()};
  if (out.width_px <= 0 || out.height_px <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".intrinsics: width and height must be positive"));
  }
  if (!(std::isfinite(out.fx_px) && out.fx_px > 0 && std::isfinite(out.fy_px) && out.fy_px > 0)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".intrinsics: fx_px and fy_px must be finite and > 0"));
  }
  if (!(std::isfinite(out.cx_px) && std::isfinite(out.cy_px)) || out.cx_px < 0 || out.cx_px > out.width_px ||
      out.cy_px < 0 || out.cy_px > out.height_px) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".intrinsics: principal point outside the image"));
  }
  if (!(std::isfinite(out.depth_min_m) && std::isfinite(out.depth_max_m)) || out.depth_min_m < 0 ||
      (out.depth_max_m != 0 && out.depth_max_m <= out.depth_min_m)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".intrinsics: depth range must satisfy 0 <= min < max"));
  }
  return out;
}

}  // namespace

absl::StatusOr<ImageEncoding> FromProto(common::v1::ImageEncoding encoding, absl::string_view field) {
  switch (encoding) {
    case common::v1::IMAGE_ENCODING_PNG:
      return ImageEncoding::kPng;
    case common::v1::IMAGE_ENCODING_JPEG:
      return ImageEncoding::kJpeg;
    case common::v1::IMAGE_ENCODING_RAW_RGB8:
      return ImageEncoding::kRawRgb8;
    case common::v1::IMAGE_ENCODING_RAW_DEPTH_F32:
      return ImageEncoding::kRawDepthF32;
    case common::v1::IMAGE_ENCODING_RAW_DEPTH_U16_MM:
      return ImageEncoding::kRawDepthU16Mm;
    default:
      return absl::InvalidArgumentError(absl::StrCat(field, ".encoding: unspecified or unsupported (",
                                                     common::v1::ImageEncoding_Name(encoding), ")"));
  }
}

common::v1::ImageEncoding ToProto(ImageEncoding encoding) {
  switch (encoding) {
    case ImageEncoding::kPng:
      return common::v1::IMAGE_ENCODING_PNG;
    case ImageEncoding::kJpeg:
      return common::v1::IMAGE_ENCODING_JPEG;
    case ImageEncoding::kRawRgb8:
      return common::v1::IMAGE_ENCODING_RAW_RGB8;
    case ImageEncoding::kRawDepthF32:
      return common::v1::IMAGE_ENCODING_RAW_DEPTH_F32;
    case ImageEncoding::kRawDepthU16Mm:
      return common::v1::IMAGE_ENCODING_RAW_DEPTH_U16_MM;
  }
  return common::v1::IMAGE_ENCODING_UNSPECIFIED;
}

absl::StatusOr<cv::Mat> DecodeColor(const common::v1::Observation& observation, absl::string_view field,
                                    const ImageLimits& limits) {
  if (!observation.has_color()) return absl::InvalidArgumentError(absl::StrCat(field, ".color: required"));
  const std::string color_field = absl::StrCat(field, ".color");
  ASSIGN_OR_RETURN(ImageEncoding encoding, FromProto(observation.color().encoding(), color_field));
  absl::StatusOr<cv::Mat> color = DecodeColorImage(FromProtoImage(observation.color(), encoding), limits);
  if (!color.ok()) return Prefix(color_field, color.status());
  return color;
}

absl::StatusOr<RgbdObservation> Decode(const common::v1::Observation& observation, absl::string_view field,
                                       const ImageLimits& limits) {
  RgbdObservation out;
  ASSIGN_OR_RETURN(out.intrinsics, CheckIntrinsics(observation.intrinsics(), field));
  ASSIGN_OR_RETURN(out.color_rgb8, DecodeColor(observation, field, limits));
  if (!observation.has_depth()) return absl::InvalidArgumentError(absl::StrCat(field, ".depth: required"));
  const std::string depth_field = absl::StrCat(field, ".depth");
  ASSIGN_OR_RETURN(ImageEncoding depth_encoding, FromProto(observation.depth().encoding(), depth_field));
  absl::StatusOr<cv::Mat> depth = DecodeDepthImage(FromProtoImage(observation.depth(), depth_encoding), limits);
  if (!depth.ok()) return Prefix(depth_field, depth.status());
  out.depth_m = std::move(*depth);
  if (out.color_rgb8.cols != out.intrinsics.width_px || out.color_rgb8.rows != out.intrinsics.height_px) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".color: ", out.color_rgb8.cols, "x",
                                                   out.color_rgb8.rows, " does not match intrinsics ",
                                                   out.intrinsics.width_px, "x", out.intrinsics.height_px));
  }
  if (out.depth_m.cols != out.intrinsics.width_px || out.depth_m.rows != out.intrinsics.height_px) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".depth: ", out.depth_m.cols, "x", out.depth_m.rows,
                                                   " does not match intrinsics ", out.intrinsics.width_px,
                                                   "x", out.intrinsics.height_px));
  }
  ASSIGN_OR_RETURN(out.camera_in_world,
                   geometry::FromProto(observation.camera_pose(), absl::StrCat(field, ".camera_pose")));
  if (observation.has_capture_time()) {
    out.capture_time = absl::FromUnixMicros(TimeUtil::TimestampToMicroseconds(observation.capture_time()));
  }
  out.cell_id = observation.cell_id();
  out.world_id = observation.world_id();
  return out;
}

absl::StatusOr<common::v1::Observation> Encode(const RgbdObservation& observation,
                                               ImageEncoding color_encoding, ImageEncoding depth_encoding,
                                               int jpeg_quality) {
  common::v1::Observation out;
  ASSIGN_OR_RETURN(EncodedImage color, EncodeColorImage(observation.color_rgb8, color_encoding, jpeg_quality));
  ASSIGN_OR_RETURN(EncodedImage depth, EncodeDepthImage(observation.depth_m, depth_encoding));
  *out.mutable_color() = ToProtoImage(color);
  *out.mutable_depth() = ToProtoImage(depth);
  *out.mutable_intrinsics() = geometry::ToProto(observation.intrinsics);
  *out.mutable_camera_pose() = geometry::ToProto(observation.camera_in_world);
  *out.mutable_capture_time() = TimeUtil::MicrosecondsToTimestamp(absl::ToUnixMicros(observation.capture_time));
  out.set_cell_id(observation.cell_id);
  out.set_world_id(observation.world_id);
  return out;
}

}  // namespace exs2d::observation
