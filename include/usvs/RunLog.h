#pragma once
/** \file RunLog.h
 *  The outputs of `usvs run` (../shared/contract.md): log.csv written and flushed row by
 *  row as the loop goes, summary.json at the end, and the B-scans with the current
 *  (green) and desired (red) contours drawn. */
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "usvs/MjpegAvi.h"
#include "usvs/ServoSession.h"

namespace usvs {

/** log.csv: one row per control iteration, SI units, header first, flushed every row, so
 *  that a run killed mid-way leaves every completed iteration readable. Columns:
 *  iter, time_s, the measured features (xg, yg, alpha, area, l1, and skew with
 *  servo.features six), the desired ones (_d), the velocity sent in the
 *  probe frame (vx..wz), the probe pose after the motion (tx..tuz), then the true features
 *  (_true), the Dice of the segmented region against the true section, cond(L), the number
 *  of grazing contour points, whether the velocity was saturated, the contour's
 *  iterations and whether it succeeded, whether the frame was dropped (black or frozen),
 *  the contour points whose normal is the model's fallback, and the mean angle [rad]
 *  between the model's normals and the true surface normals. Unavailable values: nan. */
class CsvRunLog : public ServoObserver {
 public:
  /** \throws std::runtime_error when the file cannot be written */
  /** \param count features logged: 5, or 6 with the skew invariant (servo.features six) */
  CsvRunLog(const std::string& path, const Features& s_star, int count = Features::size);
  void onIteration(const IterationRecord& r) override;
  /** The column names, in order, for \p count features. */
  static std::vector<std::string> columns(int count = Features::size);

 private:
  std::ofstream out_;
  Features s_star_;
  int count_;
};

/** A video of the run: each frame's B-scan with the current (green) and desired (red)
 *  contours, Motion-JPEG in AVI at the loop's rate; also logs to \p next. */
class RunVideo : public ServoObserver {
 public:
  /** \throws InputError naming \p path when the video cannot be opened for writing */
  RunVideo(const std::string& path, double rate_hz, const ImageGeometry& image, std::vector<Eigen::Vector2d> desired_px,
           ServoObserver& next);
  void onIteration(const IterationRecord& r) override;
  /** Completes the file (MjpegAviWriter::close). \throws InputError when a frame was lost */
  void close() { writer_.close(); }

 private:
  MjpegAviWriter writer_;
  std::vector<Eigen::Vector2d> desired_px_;
  ServoObserver& next_;
};

/** summary.json of a run: status, iterations, final_error, final_pose, desired_pose,
 *  cond_L_desired, dice_final_vs_desired, timing_ms (median per stage), and more. */
nlohmann::json runSummary(const Config& config, const Teaching& teaching, const RunResult& result,
                          const StageTimer& timer);

/** figures/initial.png, desired.png and final.png in \p dir: the first and the last segmented
 *  frames of \p result with their contours (green) and the taught one (red), and the taught
 *  B-scan with its own; a frame the run did not have is not written. */
void writeBScanFigures(const std::string& dir, const Teaching& teaching, const RunResult& result);

/** Fractional bits of the sub-pixel coordinates given to OpenCV's drawing functions
 *  (their `shift` argument): a point (u, v) [px] is drawn at (u·2^kDrawShift, v·2^kDrawShift). */
constexpr int kDrawShift = 4;

/** \p p [px] in OpenCV's fixed-point drawing coordinates, kDrawShift fractional bits. */
cv::Point drawPoint(const Eigen::Vector2d& p);

/** The points \p p [px] as a polyline in drawing coordinates (drawPoint of each). */
std::vector<cv::Point> drawPolyline(const std::vector<Eigen::Vector2d>& p);

/** The B-scan in colour with \p current (green) and \p desired (red) contours in pixels. */
cv::Mat3b drawContours(const BScan& image, const std::vector<Eigen::Vector2d>& current_px,
                       const std::vector<Eigen::Vector2d>& desired_px);

}  // namespace usvs
