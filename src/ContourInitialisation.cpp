#include "usvs/ContourInitialisation.h"

#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace usvs {
namespace {

/** A connected component of one Otsu class. */
struct Candidate {
  double area = 0;
  Eigen::Vector2d centroid{0, 0};
  double border_fraction = 0;  ///< share of the image's border pixels that belong to it
};

std::vector<Candidate> components(const cv::Mat1b& mask) {
  cv::Mat1i labels;
  cv::Mat stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<int> border(count, 0);
  const int W = mask.cols, H = mask.rows;
  for (int u = 0; u < W; ++u) ++border[labels(0, u)], ++border[labels(H - 1, u)];
  for (int v = 1; v < H - 1; ++v) ++border[labels(v, 0)], ++border[labels(v, W - 1)];
  const double perimeter = 2.0 * (W + H) - 4;
  std::vector<Candidate> out;
  for (int i = 1; i < count; ++i) {
    Candidate c;
    c.area = stats.at<int>(i, cv::CC_STAT_AREA);
    c.centroid = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
    c.border_fraction = border[i] / perimeter;
    out.push_back(c);
  }
  return out;
}

}  // namespace

std::optional<Circle> automaticInitialCircle(const BScan& image, const ContourConfig& config, std::string* why) {
  cv::Mat1b smooth, bright, dark;
  if (config.init_smoothing_px > 0)
    cv::GaussianBlur(image.pixels, smooth, cv::Size(), config.init_smoothing_px, config.init_smoothing_px,
                     cv::BORDER_REPLICATE);
  else smooth = image.pixels.clone();
  cv::threshold(smooth, bright, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::bitwise_not(bright, dark);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  std::vector<Candidate> all;
  for (cv::Mat1b* mask : {&dark, &bright}) {
    if ((mask == &dark && config.contrast == "bright") || (mask == &bright && config.contrast == "dark")) continue;
    cv::morphologyEx(*mask, *mask, cv::MORPH_OPEN, kernel);
    for (const Candidate& c : components(*mask)) all.push_back(c);
  }
  const double min_area = M_PI * 4 * config.min_radius_px * config.min_radius_px;
  const Eigen::Vector2d centre(0.5 * (image.pixels.cols - 1), 0.5 * (image.pixels.rows - 1));
  const double R = 0.5 * std::min(image.pixels.cols, image.pixels.rows);
  const Candidate* best = nullptr;
  double best_score = 0;
  for (const Candidate& c : all) {
    if (c.area < min_area) continue;
    const double d = (c.centroid - centre).norm() / R, inner = 1 - c.border_fraction;
    const double score = c.area / (1 + d * d) * inner * inner;
    if (score > best_score) {
      best_score = score;
      best = &c;
    }
  }
  if (!best) {
    if (why) *why = "no region of either Otsu class is larger than a disc of radius 2·contour.min_radius_px";
    return std::nullopt;
  }
  return Circle{best->centroid, std::sqrt(best->area / M_PI)};
}

}  // namespace usvs
