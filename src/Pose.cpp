#include "usvs/Pose.h"

#include <cmath>
#include <sstream>
#include <vector>

#include <visp3/core/vpPoseVector.h>

#include "usvs/Error.h"

namespace usvs {

vpHomogeneousMatrix Pose::matrix() const {
  return vpHomogeneousMatrix(vpTranslationVector(t_m.x(), t_m.y(), t_m.z()),
                             vpThetaUVector(thetau_rad.x(), thetau_rad.y(), thetau_rad.z()));
}

Pose Pose::fromMatrix(const vpHomogeneousMatrix& aMb) {
  const vpPoseVector p(aMb);
  Pose pose;
  pose.t_m = {p[0], p[1], p[2]};
  pose.thetau_rad = {p[3], p[4], p[5]};
  return pose;
}

std::array<double, 6> Pose::vector() const {
  return {t_m.x(), t_m.y(), t_m.z(), thetau_rad.x(), thetau_rad.y(), thetau_rad.z()};
}

Pose parsePose(const std::string& text, const std::string& argument) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double value = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(value)) throw std::invalid_argument(item);
      values.push_back(value);
    } catch (const std::exception&) {
      throw InputError(argument, "six finite numbers x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg", "'" + text + "'");
    }
  }
  if (values.size() != 6)
    throw InputError(argument, "six finite numbers x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg", "'" + text + "'");
  Pose pose;
  pose.t_m = Eigen::Vector3d(values[0], values[1], values[2]) * 1e-3;
  pose.thetau_rad = Eigen::Vector3d(values[3], values[4], values[5]) * (M_PI / 180.0);
  return pose;
}

Eigen::Vector3d toEigen(const vpTranslationVector& t) { return {t[0], t[1], t[2]}; }

Eigen::Matrix3d toEigen(const vpRotationMatrix& R) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R[i][j];
  return m;
}

Eigen::Matrix3d rotationOf(const Eigen::Vector3d& thetau_rad) {
  return toEigen(vpRotationMatrix(vpThetaUVector(thetau_rad.x(), thetau_rad.y(), thetau_rad.z())));
}

Screw toScrew(const vpColVector& v) {
  Screw s;
  for (int i = 0; i < 6; ++i) s(i) = v[i];
  return s;
}

vpColVector toColVector(const Screw& v) {
  vpColVector c(6);
  for (int i = 0; i < 6; ++i) c[i] = v(i);
  return c;
}

Eigen::Vector3d transformPoint(const vpHomogeneousMatrix& aMb, const Eigen::Vector3d& bP) {
  return toEigen(aMb.getRotationMatrix()) * bP + toEigen(aMb.getTranslationVector());
}

vpHomogeneousMatrix homogeneous(const Eigen::Matrix3d& aRb, const Eigen::Vector3d& atb) {
  vpHomogeneousMatrix aMb;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) aMb[r][c] = aRb(r, c);
    aMb[r][3] = atb(r);
  }
  return aMb;
}

}  // namespace usvs
