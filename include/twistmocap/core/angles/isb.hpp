#pragma once
// The fixed relation between ISB segment axes and ours (DESIGN §4), written once.
//
//   ISB (Wu et al. 2002, 2005): X anterior, Y superior (proximal), Z right (lateral on the right side)
//   ours (REP 103):             x forward,  y left,               z up
//
// so X_isb = x, Y_isb = z, Z_isb = −y: ours_R_isb = Rx(+90°), columns = ISB axes in ours.
// Segment frames coincide with the root frame in the N-pose, in both conventions, so a
// relative rotation parent_R_child changes basis by conjugation with ours_R_isb.
//
// Left side: ISB defines its angles for the right side and mirrors the left one in the
// sagittal plane, so that the same anatomical motion gives the same sign on both sides.
// We mirror the left side's rotation (reflection y → −y, i.e. Z_isb → −Z_isb) and then use
// the right-side definitions: flexion keeps its sign, ab/adduction and axial rotation flip.

#include <Eigen/Core>

#include "twistmocap/core/body/segment.hpp"

namespace twistmocap {

/// Columns: the ISB axes X, Y, Z expressed in our axes.
inline Eigen::Matrix3d ours_R_isb() {
  Eigen::Matrix3d R;
  R << 1.0, 0.0, 0.0,   //
      0.0, 0.0, -1.0,   //
      0.0, 1.0, 0.0;
  return R;
}

/// A relative rotation expressed in our axes → the same rotation in ISB axes.
inline Eigen::Matrix3d to_isb_axes(const Eigen::Matrix3d& R_ours) {
  const Eigen::Matrix3d A = ours_R_isb();
  return A.transpose() * R_ours * A;
}

/// Inverse of to_isb_axes().
inline Eigen::Matrix3d from_isb_axes(const Eigen::Matrix3d& R_isb) {
  const Eigen::Matrix3d A = ours_R_isb();
  return A * R_isb * A.transpose();
}

/// Mirror image of a rotation in the sagittal plane (our y → −y): M R M, M = diag(1, −1, 1).
/// A proper rotation again; its own inverse.
inline Eigen::Matrix3d mirror_sagittal(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d m(1.0, -1.0, 1.0);
  return m.asDiagonal() * R * m.asDiagonal();
}

/// parent_R_child in our axes → the right-side-equivalent rotation in ISB axes
/// (mirrored first when `side` is Left).
inline Eigen::Matrix3d isb_relative_rotation(const Eigen::Matrix3d& parent_R_child, Side side) {
  return to_isb_axes(side == Side::Left ? mirror_sagittal(parent_R_child) : parent_R_child);
}

/// Inverse of isb_relative_rotation().
inline Eigen::Matrix3d ours_relative_rotation(const Eigen::Matrix3d& R_isb, Side side) {
  const Eigen::Matrix3d R = from_isb_axes(R_isb);
  return side == Side::Left ? mirror_sagittal(R) : R;
}

}  // namespace twistmocap
