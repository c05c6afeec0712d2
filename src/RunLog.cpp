#include "usvs/RunLog.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <visp3/core/vpMath.h>
#include <visp3/core/vpThetaUVector.h>
#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"
#include "usvs/PngFile.h"

namespace usvs {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::vector<double> toVector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

std::vector<double> toVector(const Pose& p) {
  const auto a = p.vector();
  return std::vector<double>(a.begin(), a.end());
}

/** JSON has no NaN: unavailable numbers are null. */
nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

std::vector<std::string> CsvRunLog::columns(int count) {
  const std::vector<const char*> names = Features::names(count);
  std::vector<std::string> c{"iter", "time_s"};
  for (const char* n : names) c.push_back(n);
  for (const char* n : names) c.push_back(std::string(n) + "_d");
  for (const char* n : {"vx", "vy", "vz", "wx", "wy", "wz", "tx", "ty", "tz", "tux", "tuy", "tuz"}) c.push_back(n);
  for (const char* n : names) c.push_back(std::string(n) + "_true");
  for (const char* n : {"dice_segmented", "cond_L", "grazing_points", "saturated", "contour_iterations", "contour_ok",
                        "frame_dropped", "fallback_points", "normal_error", "ncc", "search_phase", "search_sigma"})
    c.push_back(n);
  return c;
}

CsvRunLog::CsvRunLog(const std::string& path, const Features& s_star, int count)
    : out_(path), s_star_(s_star), count_(count) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_.precision(std::numeric_limits<double>::max_digits10);  // exact round trip
  const auto c = columns(count_);
  for (std::size_t i = 0; i < c.size(); ++i) out_ << (i ? "," : "") << c[i];
  out_ << std::endl;
}

void CsvRunLog::onIteration(const IterationRecord& r) {
  const bool ok = r.measurement && r.measurement->ok();
  std::vector<double> row{double(r.iteration), r.time_s};
  const Eigen::VectorXd s = ok ? r.measurement->s.vector(count_) : Eigen::VectorXd::Constant(count_, kNan);
  for (double x : toVector(s)) row.push_back(x);
  for (double x : toVector(s_star_.vector(count_))) row.push_back(x);
  for (double x : toVector(r.v)) row.push_back(x);
  for (double x : toVector(r.pose_after)) row.push_back(x);
  const Eigen::VectorXd st =
      r.truth && r.truth->cuts ? r.truth->features.vector(count_) : Eigen::VectorXd::Constant(count_, kNan);
  for (double x : toVector(st)) row.push_back(x);
  row.push_back(r.dice_segmented >= 0 ? r.dice_segmented : kNan);
  row.push_back(ok ? r.cond_L : kNan);
  row.push_back(ok ? double(r.measurement->interaction.diagnostics.grazing_points) : kNan);
  row.push_back(r.saturated ? 1 : 0);
  row.push_back(r.measurement ? r.measurement->report.iterations : 0);
  row.push_back(ok ? 1 : 0);
  row.push_back(r.frame_dropped ? 1 : 0);
  row.push_back(ok ? double(r.fallback_points) : kNan);
  row.push_back(r.normal_error_rad);
  row.push_back(r.ncc);
  row.push_back(double(static_cast<int>(r.search_phase)));
  row.push_back(r.search_sigma);
  for (std::size_t i = 0; i < row.size(); ++i) out_ << (i ? "," : "") << row[i];
  out_ << std::endl;  // flushed: a killed run leaves every completed row
}

RunVideo::RunVideo(const std::string& path, double rate_hz, const ImageGeometry& image,
                   std::vector<Eigen::Vector2d> desired_px, ServoObserver& next)
    : writer_(path, rate_hz, cv::Size(image.width, image.height)), desired_px_(std::move(desired_px)), next_(next) {}

void RunVideo::onIteration(const IterationRecord& r) {
  next_.onIteration(r);
  const std::vector<Eigen::Vector2d> none;
  const bool ok = r.measurement && r.measurement->ok();
  writer_.write(drawContours(*r.image, ok ? r.measurement->contour_px : none, desired_px_));
}

nlohmann::json runSummary(const Config& config, const Teaching& teaching, const RunResult& result,
                          const StageTimer& timer) {
  nlohmann::json j;
  j["status"] = toString(result.status);
  j["message"] = result.message;
  j["iterations"] = result.iterations;
  j["final_error"] = toVector(result.final_error);
  j["final_pose"] = toVector(result.final_pose);
  j["desired_pose"] = toVector(config.probe.desired);
  j["initial_pose"] = toVector(config.probe.initial);
  const int count = featureCount(config.servo.features);
  j["s_desired"] = toVector(teaching.measurement.s.vector(count));
  j["feature_names"] = Features::names(count);
  // An online model has no normals at the desired pose before moving: there, the cond(L) at
  // the last frame (where s = s* once converged) stands for it.
  j["cond_L_desired"] = number(config.model.kind == ModelKind::online ? result.cond_L_final : teaching.cond_L);
  j["cond_L_final"] = number(result.cond_L_final);
  j["model"] = toString(config.model.kind);
  j["near_singular_desired"] = teaching.near_singular;
  j["dice_final_vs_desired"] = result.dice_final_vs_desired >= 0 ? number(result.dice_final_vs_desired) : nullptr;
  nlohmann::json timing;
  for (const Stage stage : kStages)
    if (timer.has(stage)) timing[toString(stage)] = timer.median(stage);
  j["timing_ms"] = timing;
  j["reply_ms"] = {{"median", quantile(result.reply_ms, 0.5)}, {"p99", quantile(result.reply_ms, 0.99)}};
  j["out_of_order_frames"] = result.out_of_order_frames;
  j["warnings"] = result.warnings;
  if (const auto& p = result.plane_search)
    j["plane_search"] = {{"phase", toString(p->phase)},  {"found", p->found}, {"best_ncc", number(p->best_ncc)},
                         {"swept_mm", 1e3 * p->swept_m}, {"legs", p->legs},   {"hops", p->hops}};
  if (const auto& m = result.refined_model) {
    const vpThetaUVector tu(homogeneous(m->estimate.wRo, Eigen::Vector3d::Zero()).getRotationMatrix());
    j["refined_model"] = {{"center_mm", toVector(1e3 * m->estimate.center_m)},
                          {"semi_axes_mm", toVector(1e3 * m->estimate.semi_axes_m)},
                          {"rotation_deg", {vpMath::deg(tu[0]), vpMath::deg(tu[1]), vpMath::deg(tu[2])}},
                          {"points", m->points}};
  }
  return j;
}

void writeBScanFigures(const std::string& dir, const Teaching& teaching, const RunResult& result) {
  const std::string figures = dir + "/figures/";
  const auto& desired_px = teaching.measurement.contour_px;
  auto write = [&](const std::string& name, const BScan& b, const std::vector<Eigen::Vector2d>& contour_px) {
    if (!writePngImage(figures + name, drawContours(b, contour_px, desired_px)))
      throw InputError(figures + name, "a writable PNG path");
  };
  write("desired.png", teaching.image, desired_px);
  if (!result.initial_image.pixels.empty()) write("initial.png", result.initial_image, result.initial_contour_px);
  if (!result.final_image.pixels.empty()) write("final.png", result.final_image, result.final_contour_px);
}

cv::Point drawPoint(const Eigen::Vector2d& p) {
  constexpr double kScale = 1 << kDrawShift;
  return {int(std::lround(p.x() * kScale)), int(std::lround(p.y() * kScale))};
}

std::vector<cv::Point> drawPolyline(const std::vector<Eigen::Vector2d>& p) {
  std::vector<cv::Point> poly;
  poly.reserve(p.size());
  for (const Eigen::Vector2d& x : p) poly.push_back(drawPoint(x));
  return poly;
}

cv::Mat3b drawContours(const BScan& image, const std::vector<Eigen::Vector2d>& current_px,
                       const std::vector<Eigen::Vector2d>& desired_px) {
  cv::Mat3b colour;
  cv::cvtColor(image.pixels, colour, cv::COLOR_GRAY2BGR);
  auto draw = [&](const std::vector<Eigen::Vector2d>& c, const cv::Scalar& bgr) {
    if (c.empty()) return;
    cv::polylines(colour, drawPolyline(c), true, bgr, 1, cv::LINE_AA, kDrawShift);
  };
  draw(desired_px, cv::Scalar(0, 0, 255));
  draw(current_px, cv::Scalar(0, 255, 0));
  return colour;
}

}  // namespace usvs
