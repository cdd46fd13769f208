// A pinhole camera's intrinsics and its valid depth range: the one type the cell file, the observation codec,
// the demonstration records and the arm gateway's cameras all use (JSON and proto keep their own field names;
// the converters map them onto this).
//
// Units: pixels for the image size, focal lengths and principal point (image x right, y down, origin at the
// top-left pixel's corner); meters along the optical axis for the depth range. A depth_max_m of 0 means "no
// upper bound given" where a reader accepts that (common/observation/proto_observation.h says where).
//
// Thread-safety: a plain value.
#ifndef EXS2D_COMMON_GEOMETRY_CAMERA_INTRINSICS_H_
#define EXS2D_COMMON_GEOMETRY_CAMERA_INTRINSICS_H_

namespace exs2d::geometry {

struct CameraIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double depth_min_m = 0.0;
  double depth_max_m = 0.0;

  friend bool operator==(const CameraIntrinsics& a, const CameraIntrinsics& b) {
    return a.width_px == b.width_px && a.height_px == b.height_px && a.fx_px == b.fx_px &&
           a.fy_px == b.fy_px && a.cx_px == b.cx_px && a.cy_px == b.cy_px && a.depth_min_m == b.depth_min_m &&
           a.depth_max_m == b.depth_max_m;
  }
  friend bool operator!=(const CameraIntrinsics& a, const CameraIntrinsics& b) { return !(a == b); }
};

}  // namespace exs2d::geometry

#endif  // EXS2D_COMMON_GEOMETRY_CAMERA_INTRINSICS_H_
