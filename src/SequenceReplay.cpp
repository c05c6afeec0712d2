#include "usvs/SequenceReplay.h"

#include <cmath>
#include <cstdio>

#include "usvs/Error.h"
#include "usvs/Pose.h"

namespace usvs {

namespace {

constexpr double kTolerance = 1e-3;  ///< relative, on pixel sizes and on the axes' cosine

std::string transformKey(std::size_t n) {
  char key[64];
  std::snprintf(key, sizeof key, "Seq_Frame%04zu_ImageToReferenceTransform", n);
  return key;
}

}  // namespace

vpHomogeneousMatrix probePoseOfImageToReference(const Eigen::Matrix4d& rMi, int width) {
  const Eigen::Vector3d a_u = rMi.block<3, 1>(0, 0), a_v = rMi.block<3, 1>(0, 1);
  const Eigen::Vector3d x = a_u.normalized(), y = a_v.normalized(), z = x.cross(y);
  const Eigen::Vector3d t_m = 1e-3 * (rMi.block<3, 1>(0, 3) + 0.5 * (width - 1) * a_u);
  Eigen::Matrix3d wRp;
  wRp << x, y, z;
  return homogeneous(wRp, t_m);
}

SequenceReplay::SequenceReplay(TrackedSequence sequence, const std::string& source, double frame_period_s)
    : sequence_(std::move(sequence)), frame_period_s_(frame_period_s) {
  double pixel_mm = 0;
  for (std::size_t n = 0; n < sequence_.frames.size(); ++n) {
    const TrackedFrame& f = sequence_.frames[n];
    if (f.timestamp_s != 0) timestamps_ = true;
    if (!f.valid) continue;
    const Eigen::Vector3d a_u = f.rMi.block<3, 1>(0, 0), a_v = f.rMi.block<3, 1>(0, 1);
    const double su = a_u.norm(), sv = a_v.norm();
    const std::string where = source + ": " + transformKey(n);
    if (!(su > 0) || std::abs(su - sv) > kTolerance * su || std::abs(a_u.dot(a_v)) > kTolerance * su * sv)
      throw InputError(where, "square pixels on orthogonal axes (columns 1 and 2 of equal length, orthogonal)",
                       "steps of " + std::to_string(su) + " and " + std::to_string(sv) + " mm, cosine " +
                           std::to_string(a_u.dot(a_v) / (su * sv)));
    if (valid_ == 0) pixel_mm = su;
    if (std::abs(su - pixel_mm) > kTolerance * pixel_mm)
      throw InputError(where, "the pixel size of the first valid frame, " + std::to_string(pixel_mm) + " mm",
                       std::to_string(su) + " mm");
    ++valid_;
  }
  if (valid_ == 0) throw InputError(source, "a frame whose transform status is OK", "none");
  geometry_ = ImageGeometry{sequence_.width, sequence_.height, 1e-3 * pixel_mm};
}

bool SequenceReplay::next(Frame& frame) {
  for (; next_ < sequence_.frames.size(); ++next_) {
    const TrackedFrame& f = sequence_.frames[next_];
    if (!f.valid) {
      ++skipped_;
      continue;
    }
    const cv::Mat1b pixels(sequence_.height, sequence_.width, const_cast<std::uint8_t*>(sequence_.frame(next_)));
    frame.image = BScan(pixels.clone(), geometry_);
    frame.wMp = probePoseOfImageToReference(f.rMi, sequence_.width);
    frame.time_s = timestamps_ ? f.timestamp_s : double(next_) * frame_period_s_;
    frame.received_s = now_s_ = frame.time_s;
    frame.always_new = false;
    ++next_;
    return true;
  }
  return false;
}

RunStatus SequenceReplay::endStatus() const {
  return next_ < sequence_.frames.size() ? RunStatus::running : RunStatus::end_of_sequence;
}

std::string SequenceReplay::endMessage() const {
  if (next_ < sequence_.frames.size()) return {};
  return "the sequence ended: " + std::to_string(valid_) + " of its " + std::to_string(sequence_.frames.size()) +
         " frames replayed, " + std::to_string(skipped_) + " skipped (transform status not OK)";
}

void SequenceReplay::rewind() { next_ = skipped_ = 0; }

}  // namespace usvs
