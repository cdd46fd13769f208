// Internal geometry helpers of common/robot (not part of the public API): exact capsule-capsule distance and
// a distance between two primitive shapes (capsule or box) that falls back to FCL.
//
// Units: meters. Thread-safe (pure functions).
#ifndef EXS2D_COMMON_ROBOT_SHAPE_DISTANCE_H_
#define EXS2D_COMMON_ROBOT_SHAPE_DISTANCE_H_

#include "Eigen/Geometry"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace exs2d::robot::internal {

// Squared distance between segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision Detection, 5.1.9).
double SegmentSegmentSquaredDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                     const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

// Distance between two FCL geometries at the given poses; <= 0 when they intersect.
double GeometryDistance(const fcl::CollisionGeometry<double>& a, const Eigen::Isometry3d& pose_a,
                        const fcl::CollisionGeometry<double>& b, const Eigen::Isometry3d& pose_b);

}  // namespace exs2d::robot::internal

#endif  // EXS2D_COMMON_ROBOT_SHAPE_DISTANCE_H_
