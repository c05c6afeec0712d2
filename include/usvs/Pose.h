#pragma once
/** \file Pose.h
 *  Probe poses: (t, θu) in SI, homogeneous matrices, and the POSE string of the CLI. */
#include <array>
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

namespace usvs {

using Screw = Eigen::Matrix<double, 6, 1>;  ///< (vx, vy, vz, ωx, ωy, ωz) [m/s, rad/s], probe frame

/** A pose as translation t [m] and θu rotation vector [rad] (vpPoseVector convention). */
struct Pose {
  Eigen::Vector3d t_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d thetau_rad = Eigen::Vector3d::Zero();

  /** The homogeneous matrix aMb that this pose describes. */
  vpHomogeneousMatrix matrix() const;
  /** The pose of a homogeneous matrix. */
  static Pose fromMatrix(const vpHomogeneousMatrix& aMb);
  /** (tx, ty, tz, θux, θuy, θuz), metres and radians: the layout of logs and summaries. */
  std::array<double, 6> vector() const;
};

/** Parses the CLI's POSE, "x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg" (θu in degrees).
 *  \throws InputError naming \p argument when it is not six finite numbers. */
Pose parsePose(const std::string& text, const std::string& argument);

/** Converts between Eigen and ViSP 3-vectors / rotations. */
Eigen::Vector3d toEigen(const vpTranslationVector& t);
Eigen::Matrix3d toEigen(const vpRotationMatrix& R);
/** The rotation of the θu vector \p thetau_rad [rad] (ViSP's vpThetaUVector). */
Eigen::Matrix3d rotationOf(const Eigen::Vector3d& thetau_rad);
/** The screw of ViSP's 6-vector (vx, vy, vz, ωx, ωy, ωz) \p v, and back; \p v must have 6 rows. */
Screw toScrew(const vpColVector& v);
vpColVector toColVector(const Screw& v);
Eigen::Vector3d transformPoint(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& bP);
/** The homogeneous matrix aMb of the rotation \p aRb (orthonormal, det +1) and translation \p atb [m]. */
vpHomogeneousMatrix homogeneous(const Eigen::Matrix3d& aRb, const Eigen::Vector3d& atb);

}  // namespace usvs
