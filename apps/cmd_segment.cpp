// usvs segment: the polar active contour on one B-mode image (contract.md, "Commands").
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "usvs/BModeImage.h"
#include "usvs/ContourInitialisation.h"
#include "usvs/Error.h"
#include "usvs/PngFile.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/RunLog.h"

namespace usvs::app {
namespace {

/** Parses --init "U,V" or "U,V,R" (pixels) and checks it against the image size; a missing R
 *  is returned as 0 (to be estimated). */
Circle parseInitCircle(const std::string& text, const cv::Size& size) {
  const std::string where = "--init " + text;
  const std::string expected = "U,V or U,V,R in pixels: the centre inside the " + std::to_string(size.width) + "x" +
                               std::to_string(size.height) + " image and a radius R > 0";
  std::vector<double> x;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      throw InputError(where, expected);
    }
    if (used != item.size() || !std::isfinite(v)) throw InputError(where, expected);
    x.push_back(v);
  }
  if (x.size() < 2 || x.size() > 3 || (x.size() == 3 && x[2] <= 0) || x[0] < 0 || x[1] < 0 || x[0] > size.width - 1 ||
      x[1] > size.height - 1)
    throw InputError(where, expected);
  return Circle{{x[0], x[1]}, x.size() == 3 ? x[2] : 0.0};
}

/** The B-scan in colour with the initial circle (yellow) and the contour (green, or red
 *  when the segmentation failed) and its centroid. */
cv::Mat overlay(const BScan& image, const Circle& init, const PolarContour& contour, bool ok) {
  cv::Mat colour;
  cv::cvtColor(image.pixels, colour, cv::COLOR_GRAY2BGR);
  cv::circle(colour, drawPoint(init.centre_px), int(std::lround(init.radius_px * (1 << kDrawShift))),
             cv::Scalar(0, 220, 255), 1, cv::LINE_AA, kDrawShift);
  const cv::Scalar colour_contour = ok ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255);
  cv::polylines(colour, drawPolyline(contour.pointsPx()), true, colour_contour, 1, cv::LINE_AA, kDrawShift);
  const Moments m = contour.momentsPx();
  if (m.m00 > 0)
    cv::drawMarker(colour, cv::Point(int(std::lround(m.m10 / m.m00)), int(std::lround(m.m01 / m.m00))), colour_contour,
                   cv::MARKER_CROSS, 7, 1);
  return colour;
}

nlohmann::json featuresJson(const PolarContour& contour) {
  const Moments m = contour.momentsPx();
  const Features f = Features::of(m);
  return {
      {"features_px", {{"xg", f.xg}, {"yg", f.yg}, {"alpha", f.alpha}, {"area", f.a}, {"l1", f.l1}}},
      {"moments_px",
       {{"m00", m.m00}, {"m10", m.m10}, {"m01", m.m01}, {"mu20", m.mu20()}, {"mu11", m.mu11()}, {"mu02", m.mu02()}}}};
}

}  // namespace

void addSegmentCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "segment",
      "segment the object in a B-mode image with the polar Fourier active contour (paper eqs. 4-7).\n"
      "Writes DIR/contour.csv (u,v per sample, pixels), DIR/features.json (features_px, moments_px,\n"
      "iterations, time_ms = preprocessing + convergence from the initial circle, the preprocessor's\n"
      "buffers set up beforehand; status, message; pixel_mm and pixel_mm_source, image_size_px,\n"
      "frame, frame_count, scan_region_px, scan_fraction) and DIR/overlay.png (initial circle yellow,\n"
      "contour green). Exit status: 0 segmented; 1 the\n"
      "segmentation failed (collapsed, left the image, low contrast, weak edge, not converged, not\n"
      "star-shaped: the message says which; only features.json and a red overlay.png are written);\n"
      "2 bad input (unreadable image, bad --frame, bad --init, bad config).");
  auto options = std::make_shared<ConfigOptions>();
  auto image_path = std::make_shared<std::string>();
  auto init = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto frame = std::make_shared<int>(0);
  auto write_image = std::make_shared<bool>(false);
  cmd->add_option("image", *image_path,
                  "B-mode image: PNG (its pixel size is the config's image.pixel_mm), or DICOM (told by its content;\n"
                  "grey, RGB, YBR or palette, converted to grey; the pixel size and the scan part from its ultrasound\n"
                  "region; BModeImage.h)")
      ->required()
      ->type_name("IMAGE");
  options->add(*cmd, true);
  cmd->add_option("--init", *init,
                  "initial circle U,V,R in pixels (an R below contour.min_radius_mm starts at it), or a seed point "
                  "U,V whose radius is estimated from the image (default: automatic, Otsu on the smoothed image "
                  "flattened by depth, the largest region off the border nearest the centre; "
                  "ContourInitialisation.h)")
      ->type_name("U,V[,R]");
  cmd->add_option("--frame", *frame, "frame of a multi-frame DICOM, 0-based (default 0)")->type_name("N");
  cmd->add_flag("--write-image", *write_image,
                "also write DIR/image.png (the grey frame the contour saw) and DIR/scan.png (its scan mask, 255 scan)");
  cmd->add_option("--out", *out, "output folder (created)")->required()->type_name("DIR");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      const BModeImage read = readBModeImage(*image_path, *frame, config.image.pixel_m);
      const BScan& image = read.bscan;
      const ImageGeometry& geometry = image.geometry;
      const cv::Mat1b& grey = image.pixels;
      const ContourParameters parameters = config.contour.inPixels(geometry.pixel_m);

      Circle circle;
      double init_ms = 0;
      if (!init->empty()) {
        circle = parseInitCircle(*init, grey.size());
        if (circle.radius_px == 0) {
          std::string why;
          const std::optional<Circle> found = seedCircle(image, parameters, circle.centre_px, &why);
          if (!found) {
            std::cerr << "usvs segment: " << *image_path << ": no initial circle from the seed --init " << *init << ": "
                      << why << std::endl;
            return 1;
          }
          circle = *found;
        } else {
          circle = userCircle(circle.centre_px, circle.radius_px, parameters);
        }
      } else {
        const auto start = std::chrono::steady_clock::now();
        std::string why;
        const std::optional<Circle> found = automaticInitialCircle(image, parameters, &why);
        init_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        if (!found) {
          std::cerr << "usvs segment: " << *image_path << ": no initial circle: " << why << std::endl;
          return 1;
        }
        circle = *found;
      }
      std::error_code ec;
      std::filesystem::create_directories(*out, ec);
      if (ec) throw InputError("--out " + *out, "a folder that can be created", ec.message());

      Preprocessor preprocessor(parameters);
      PolarContour contour(parameters);
      // Primes the preprocessor on this image size (its buffers' allocation and first touch,
      // OpenCV's first-call set-up of the filter: about 0.3 ms, once per process), as the
      // loop's first frame does, so that time_ms is the work of one frame.
      preprocessor.intensity(image);
      const auto start = std::chrono::steady_clock::now();
      const IntensityMaps& maps = preprocessor.intensity(image);
      contour.initCircle(circle.centre_px, circle.radius_px);
      const ContourReport report = contour.segment(maps);
      const double time_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

      const std::filesystem::path dir(*out);
      nlohmann::json j = report.ok() ? featuresJson(contour) : nlohmann::json::object();
      j["iterations"] = report.iterations;
      j["time_ms"] = time_ms;
      j["init_ms"] = init_ms;
      j["init_circle_px"] = {circle.centre_px.x(), circle.centre_px.y(), circle.radius_px};
      j["status"] = toString(report.status);
      j["message"] = report.message;
      j["contrast_db"] = report.contrast_db;
      j["edge_support"] = report.edge_support;
      j["pixel_mm"] = geometry.pixel_m * 1e3;
      j["pixel_mm_source"] = toString(read.pixel_source);
      j["image_size_px"] = {geometry.width, geometry.height};
      j["frame"] = *frame;
      j["frame_count"] = read.frame_count;
      j["scan_region_px"] = {read.region.x, read.region.y, read.region.x + read.region.width - 1,
                             read.region.y + read.region.height - 1};
      j["scan_fraction"] = image.scan.empty() ? 1.0 : cv::countNonZero(image.scan) / double(image.scan.total());
      std::ofstream(dir / "features.json") << j.dump(2) << "\n";
      if (report.ok()) {
        std::ofstream csv(dir / "contour.csv");
        csv.precision(10);
        csv << "u,v\n";
        for (const Eigen::Vector2d& p : contour.pointsPx()) csv << p.x() << "," << p.y() << "\n";
      }
      if (!writePngImage((dir / "overlay.png").string(), overlay(image, circle, contour, report.ok())))
        throw InputError("--out " + *out, "a writable folder");
      if (*write_image) {
        const cv::Mat1b scan = image.scan.empty() ? cv::Mat1b(grey.size(), uchar(255)) : image.scan;
        if (!writePngImage((dir / "image.png").string(), grey) || !writePngImage((dir / "scan.png").string(), scan))
          throw InputError("--out " + *out, "a writable folder");
      }
      if (!report.ok()) {
        std::cerr << "usvs segment: " << *image_path << ": segmentation failed (" << toString(report.status)
                  << "): " << report.message << std::endl;
        return 1;
      }
      return 0;
    };
  });
}

}  // namespace usvs::app
