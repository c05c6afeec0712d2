#include "usvs/SectionTracker.h"

namespace usvs {

SectionTracker::SectionTracker(const ContourParameters& config, int features)
    : config_(config), preprocessor_(config), contour_(config), features_(features) {}

SectionMeasurement SectionTracker::measure(const BScan& image, const vpHomogeneousMatrix& wMp,
                                           SurfaceNormalModel& model, StageTimer* timer) {
  SectionMeasurement m;
  auto t = StageTimer::Clock::now();
  if (tracking_) {
    // The maps on the band the contour reads, as the object moves by up to a band width
    // between frames; a contour that reads beyond it tracks again on the whole frame.
    const PolarContour::CurveState snake = contour_.snake();
    const IntensityMaps& band = preprocessor_.intensity(image, contour_.reach(config_.band_px));
    if (timer) t = timer->lap(Stage::preprocess, t);
    m.report = contour_.track(band);
    if (m.report.outside_region) {
      contour_.setSnake(snake);
      m.report = contour_.track(preprocessor_.intensity(image));
    }
  } else {
    const IntensityMaps& maps = preprocessor_.intensity(image);
    if (timer) t = timer->lap(Stage::preprocess, t);
    std::string why;
    const std::optional<Circle> circle = start_ ? start_ : automaticInitialCircle(image, config_, &why);
    start_.reset();
    if (!circle) {
      m.report.status = ContourStatus::no_initial_circle;
      m.report.message = "no object to start the contour on: " + why;
      if (timer) timer->lap(Stage::contour, t);
      return m;
    }
    contour_.initCircle(circle->centre_px, circle->radius_px);
    model.reset();
    m.report = contour_.segment(maps);
  }
  if (timer) t = timer->lap(Stage::contour, t);
  tracking_ = m.report.ok();
  if (!m.ok()) return m;
  m.contour_px = contour_.pointsPx();
  m.contour_xy = contour_.pointsProbe(image.geometry);
  m.moments = contour_.momentsProbe(image.geometry);
  m.s = Features::of(m.moments);
  if (timer) t = timer->lap(Stage::moments, t);
  model.update(m.contour_xy, wMp);
  m.interaction =
      interactionMatrix(m.moments, m.contour_xy, wMp, model, kDefaultGrazingThreshold, features_ > Features::size);
  if (timer) timer->lap(Stage::interaction, t);
  return m;
}

}  // namespace usvs
