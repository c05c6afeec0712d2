#include "usvs/ContourInitialisation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"

namespace usvs {
namespace {

/** Share of the image that must be void for the scene to count as an object in an anechoic
 *  medium (step 1). */
constexpr double kAnechoicShare = 0.5;
/** Quantiles of a row's grey levels taken as the tissue's level when looking for a dark and
 *  for a bright object (step 2): the object may then fill up to 70 % of a row. */
constexpr double kTissueQuantileDark = 0.7, kTissueQuantileBright = 0.3;
/** A component with at most this share of its outline on the frame counts as off the frame. */
constexpr double kMaxFrameContact = 0.02;
/** σ of the smoothing of the depth profile across rows [px] (step 2). */
constexpr double kProfileSmoothingPx = 16.0;

/** A connected component of one class. */
struct Candidate {
  double area = 0;
  Eigen::Vector2d centroid{0, 0};
  double frame_contact = 0;  ///< share of its outline on the frame (image border or void rim)
};

/** The void (step 1): the black regions (grey level 0) that touch the image border. */
cv::Mat1b borderConnectedZeros(const cv::Mat1b& image) {
  cv::Mat1b zeros = image == 0;
  cv::Mat1i labels;
  const int count = cv::connectedComponents(zeros, labels, 4, CV_32S);
  std::vector<bool> touches(count, false);
  const int W = image.cols, H = image.rows;
  for (int u = 0; u < W; ++u) touches[labels(0, u)] = touches[labels(H - 1, u)] = true;
  for (int v = 0; v < H; ++v) touches[labels(v, 0)] = touches[labels(v, W - 1)] = true;
  cv::Mat1b out(image.size(), uchar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) out(v, u) = zeros(v, u) && touches[labels(v, u)] ? 255 : 0;
  return out;
}

/** Step 2: the smoothed image divided by its depth profile, the \p quantile of each row's
 *  valid grey levels smoothed across rows (the gain left by attenuation and TGC varies with
 *  depth only), scaled to 128 for a row at the profile. Invalid pixels are 0. */
cv::Mat1b flattenedByDepth(const cv::Mat1b& smooth, const cv::Mat1b& valid, double quantile) {
  const int H = smooth.rows, W = smooth.cols;
  cv::Mat1f profile(H, 1, 0.0f), weight(H, 1, 0.0f);
  for (int v = 0; v < H; ++v) {
    int histogram[256] = {0}, n = 0;
    for (int u = 0; u < W; ++u)
      if (valid(v, u)) ++histogram[smooth(v, u)], ++n;
    if (n == 0) continue;
    int g = 0;
    for (int seen = histogram[0]; seen < quantile * n; seen += histogram[++g]) {
    }
    profile(v) = float(g) * float(n);
    weight(v) = float(n);
  }
  cv::GaussianBlur(profile, profile, cv::Size(1, 0), 1, kProfileSmoothingPx, cv::BORDER_REPLICATE);
  cv::GaussianBlur(weight, weight, cv::Size(1, 0), 1, kProfileSmoothingPx, cv::BORDER_REPLICATE);
  cv::Mat1b out(smooth.size(), uchar(0));
  for (int v = 0; v < H; ++v) {
    const float level = weight(v) > 0 ? profile(v) / weight(v) : 0.0f;
    if (!(level > 0)) continue;
    for (int u = 0; u < W; ++u)
      if (valid(v, u)) out(v, u) = cv::saturate_cast<uchar>(std::max(1.0f, 128.0f * smooth(v, u) / level));
  }
  return out;
}

/** Otsu's threshold of the non-zero pixels of \p image. */
double otsuOfNonZero(const cv::Mat1b& image) {
  std::vector<uchar> values;
  values.reserve(image.total());
  for (auto it = image.begin(); it != image.end(); ++it)
    if (*it) values.push_back(*it);
  if (values.empty()) return 0;
  cv::Mat1b row(1, int(values.size()), values.data()), ignored;
  return cv::threshold(row, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
}

/** The components of \p mask with their area, centroid and the share of their outline
 *  (pixels with a 4-neighbour outside the component) that lies on \p frame. */
std::vector<Candidate> components(const cv::Mat1b& mask, const cv::Mat1b& frame) {
  cv::Mat1i labels;
  cv::Mat stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat1b eroded;
  cv::erode(mask, eroded, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)), cv::Point(-1, -1), 1,
            cv::BORDER_CONSTANT, 0);
  std::vector<double> outline(count, 0), contact(count, 0);
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u)
      if (mask(v, u) && !eroded(v, u)) {
        outline[labels(v, u)] += 1;
        if (frame(v, u)) contact[labels(v, u)] += 1;
      }
  std::vector<Candidate> out;
  for (int i = 1; i < count; ++i) {
    Candidate c;
    c.area = stats.at<int>(i, cv::CC_STAT_AREA);
    c.centroid = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
    c.frame_contact = outline[i] > 0 ? contact[i] / outline[i] : 0.0;
    out.push_back(c);
  }
  return out;
}

}  // namespace

std::optional<Circle> automaticInitialCircle(const BScan& image, const ContourParameters& config, std::string* why) {
  const cv::Mat1b& raw = image.pixels;
  cv::Mat1b smooth;
  if (config.init_smoothing_px > 0)
    cv::GaussianBlur(raw, smooth, cv::Size(), config.init_smoothing_px, config.init_smoothing_px, cv::BORDER_REPLICATE);
  else
    smooth = raw.clone();

  // Step 1: the void and the frame (the image border and the rim of the void, as wide as the
  // smoothing blurs the void's edge).
  const cv::Mat1b zero_void = borderConnectedZeros(raw);
  const bool anechoic =
      config.contrast == ContrastKind::bright ||
      (config.contrast == ContrastKind::automatic && cv::countNonZero(zero_void) > kAnechoicShare * raw.total());
  const int rim = 2 * int(std::ceil(config.init_smoothing_px)) + 1;
  cv::Mat1b void_rim, frame(raw.size(), uchar(0));
  cv::dilate(zero_void, void_rim, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * rim + 1, 2 * rim + 1)));
  cv::rectangle(frame, cv::Rect(0, 0, raw.cols, raw.rows), 255, 1);

  // Step 2: the two classes. In an anechoic medium the void is the background itself:
  // Otsu on the smoothed grey levels. In tissue: the void and its rim are left out, and Otsu
  // runs on the grey levels flattened by their depth profile.
  cv::Mat1b dark, bright;
  if (anechoic) {
    const double t = cv::threshold(smooth, bright, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    dark = smooth <= t;
  } else {
    const cv::Mat1b valid = ~void_rim;
    frame |= void_rim;
    const cv::Mat1b for_dark = flattenedByDepth(smooth, valid, kTissueQuantileDark);
    const cv::Mat1b for_bright = flattenedByDepth(smooth, valid, kTissueQuantileBright);
    dark = (for_dark <= otsuOfNonZero(for_dark)) & valid;
    bright = (for_bright > otsuOfNonZero(for_bright)) & valid;
  }

  // Step 3: the candidates of the object's class (both with contrast auto), opened.
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  std::vector<Candidate> all;
  for (cv::Mat1b* mask : {&dark, &bright}) {
    if ((mask == &dark && config.contrast == ContrastKind::bright) ||
        (mask == &bright && config.contrast == ContrastKind::dark))
      continue;
    cv::morphologyEx(*mask, *mask, cv::MORPH_OPEN, kernel);
    for (const Candidate& c : components(*mask, frame)) all.push_back(c);
  }
  const double min_area = M_PI * 4 * config.min_radius_px * config.min_radius_px;
  const Eigen::Vector2d centre(0.5 * (raw.cols - 1), 0.5 * (raw.rows - 1));
  const double R = 0.5 * std::min(raw.cols, raw.rows);
  // Step 4: a component off the frame beats any on it (the contour fails on a curve that
  // leaves the image, and the background holds the frame); then the largest nearest the centre.
  const Candidate* best = nullptr;
  double best_score = 0;
  for (const bool off_frame_only : {true, false}) {
    for (const Candidate& c : all) {
      if (c.area < min_area || (off_frame_only && c.frame_contact > kMaxFrameContact)) continue;
      const double d = (c.centroid - centre).norm() / R, inner = 1 - c.frame_contact;
      const double score = c.area / (1 + d * d) * inner * inner;
      if (score > best_score) {
        best_score = score;
        best = &c;
      }
    }
    if (best) break;
  }
  if (!best) {
    if (why)
      *why =
          "no region of either class away from the image border is larger than a disc of radius "
          "2·contour.min_radius_px";
    return std::nullopt;
  }
  return Circle{best->centroid, std::sqrt(best->area / M_PI)};
}

std::optional<Circle> seedCircle(const BScan& image, const ContourParameters& config, const Eigen::Vector2d& seed_px,
                                 std::string* why) {
  const cv::Mat1b& raw = image.pixels;
  auto inScan = [&](double u, double v) {
    const int iu = int(std::lround(u)), iv = int(std::lround(v));
    if (iu < 0 || iv < 0 || iu >= raw.cols || iv >= raw.rows) return false;
    return image.scan.empty() || image.scan(iv, iu) != 0;
  };
  auto fail = [&](const std::string& text) -> std::optional<Circle> {
    if (why) *why = text;
    return std::nullopt;
  };
  if (!inScan(seed_px.x(), seed_px.y())) return fail("the seed lies outside the image or its scan region");
  cv::Mat1f smooth;
  raw.convertTo(smooth, CV_32F);
  if (config.init_smoothing_px > 0)
    cv::GaussianBlur(smooth, smooth, cv::Size(), config.init_smoothing_px, config.init_smoothing_px,
                     cv::BORDER_REPLICATE);
  constexpr int kRays = 32;
  const double w = std::max(2.0, config.band_px), r_min = std::max(1.0, config.min_radius_px);
  std::vector<double> radius[2];  // edges of a dark object (rising profile), of a bright one (falling)
  std::vector<double> strength[2];
  for (int k = 0; k < kRays; ++k) {
    const double theta = 2 * M_PI * k / kRays;
    const Eigen::Vector2d e(std::cos(theta), std::sin(theta));
    std::vector<float> profile;  // grey levels at 1 px steps from the seed, while in the scan
    for (double r = 0;; r += 1) {
      const Eigen::Vector2d p = seed_px + r * e;
      if (!inScan(p.x(), p.y())) break;
      profile.push_back(smooth(int(std::lround(p.y())), int(std::lround(p.x()))));
    }
    const int n = int(profile.size()), win = int(std::lround(w));
    if (n < int(r_min) + win + 1) continue;
    std::vector<double> prefix(n + 1, 0.0);
    for (int i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + profile[i];
    double best[2] = {0, 0}, best_r[2] = {0, 0};
    for (int r = int(std::ceil(r_min)); r + win <= n; ++r) {
      const double m_in = prefix[r] / r, m_out = (prefix[r + win] - prefix[r]) / win;
      const double t = (m_out - m_in) * std::sqrt(double(r) * win) / (r + win);
      if (t > best[0]) best[0] = t, best_r[0] = r;
      if (-t > best[1]) best[1] = -t, best_r[1] = r;
    }
    for (int i = 0; i < 2; ++i)
      if (best[i] > 0) radius[i].push_back(best_r[i]), strength[i].push_back(best[i]);
  }
  int polarity = config.contrast == ContrastKind::dark ? 0 : config.contrast == ContrastKind::bright ? 1 : -1;
  if (polarity < 0) {
    double sum[2] = {0, 0};
    for (int i = 0; i < 2; ++i)
      for (double t : strength[i]) sum[i] += t;
    polarity = sum[0] >= sum[1] ? 0 : 1;
  }
  std::vector<double>& r = radius[polarity];
  if (r.empty()) return fail("no ray from the seed sees an edge inside the image");
  std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(r.size() / 2), r.end());
  constexpr double kInside = 0.8;
  return Circle{seed_px, std::max(config.min_radius_px, kInside * r[r.size() / 2])};
}

Circle userCircle(const Eigen::Vector2d& centre_px, double radius_px, const ContourParameters& config) {
  return Circle{centre_px, std::max(radius_px, config.min_radius_px)};
}

Circle teachSeedCircle(const BScan& image, const ContourParameters& config, const std::vector<double>& seed_px,
                       const std::string& source_file) {
  if (seed_px.size() == 3) return userCircle({seed_px[0], seed_px[1]}, seed_px[2], config);
  std::string why;
  const std::optional<Circle> circle = seedCircle(image, config, {seed_px[0], seed_px[1]}, &why);
  if (!circle)
    throw InputError(source_file + ": contour.teach_seed_px",
                     "a point inside the object of the desired B-scan (" + why + ")");
  return *circle;
}

}  // namespace usvs
