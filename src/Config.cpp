#include "usvs/Config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "usvs/DataPaths.h"
#include "usvs/Error.h"

namespace usvs {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

/** An allowed interval of a number, and how to say it to a person. */
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  bool contains(double x) const {
    if (!std::isfinite(x)) return false;
    if (lo_open ? x <= lo : x < lo) return false;
    if (hi_open ? x >= hi : x > hi) return false;
    return true;
  }
  std::string text() const {
    std::ostringstream os;
    os << "a finite number";
    if (std::isfinite(lo) && std::isfinite(hi))
      os << " in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    else if (std::isfinite(lo))
      os << (lo_open ? " > " : " >= ") << lo;
    else if (std::isfinite(hi))
      os << (hi_open ? " < " : " <= ") << hi;
    return os.str();
  }
};
const Range kAny{};
const Range kPositive{0, kInf, true, false};
const Range kNonNegative{0, kInf, false, false};
Range closed(double lo, double hi) { return {lo, hi, false, false}; }

std::string joinPath(const std::vector<std::string>& path, const std::string& key) {
  std::string s;
  for (const auto& p : path) s += p + ".";
  return s + key;
}

/** Reads a YAML tree into the config structs; every key read is recorded, and any key
 *  left unread in a mapping is an error, so that a typo never passes silently. */
class Reader {
 public:
  Reader(const YAML::Node& root, std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {
    nodes_.push_back(root);
    read_.emplace_back();
  }

  /** Checks the top-level mapping for unknown keys; call after reading everything. */
  void finish() const { checkUnknownKeys(); }

  template <class Body>
  void section(const char* key, Body body) {
    const YAML::Node child = nodes_.back()[key];
    markRead(key);
    if (child.IsDefined() && !child.IsNull() && !child.IsMap()) fail(key, "a mapping of keys");
    path_.push_back(key);
    nodes_.push_back(child.IsMap() ? child : YAML::Node(YAML::NodeType::Map));
    read_.emplace_back();
    body();
    checkUnknownKeys();
    read_.pop_back();
    nodes_.pop_back();
    path_.pop_back();
  }

  void number(const char* key, double& x, const Range& r, double scale = 1.0) {
    const YAML::Node n = get(key);
    if (!n) return;
    const double v = scalarNumber(key, n, r.text());
    if (!r.contains(v)) fail(key, r.text(), n.Scalar());
    x = v * scale;
  }
  void integer(const char* key, int& x, int lo, int hi) {
    const YAML::Node n = get(key);
    if (!n) return;
    const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v) || v < lo || v > hi) fail(key, expected, describe(n));
    x = static_cast<int>(v);
  }
  void seed(const char* key, std::uint64_t& x) {
    const YAML::Node n = get(key);
    if (!n) return;
    long long v = -1;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v) || v < 0)
      fail(key, "a non-negative integer", describe(n));
    x = static_cast<std::uint64_t>(v);
  }
  template <class E>
  void choice(const char* key, E& x) {
    const YAML::Node n = get(key);
    if (!n) return;
    std::string expected = "one of";
    for (const char* name : ChoiceNames<E>::names) expected += std::string(" ") + name;
    if (!n.IsScalar()) fail(key, expected, describe(n));
    const auto& names = ChoiceNames<E>::names;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (n.Scalar() == names[i]) {
        x = static_cast<E>(i);
        return;
      }
    fail(key, expected, "'" + n.Scalar() + "'");
  }
  void text(const char* key, std::string& x) {
    const YAML::Node n = get(key);
    if (!n) return;
    if (!n.IsScalar()) fail(key, "a string", describe(n));
    x = n.Scalar();
  }
  template <int N>
  void vector(const char* key, Eigen::Matrix<double, N, 1>& x, const Range& r, double scale = 1.0) {
    const YAML::Node n = get(key);
    if (!n) return;
    const std::string expected = "a list of " + std::to_string(N) + " numbers, each " + r.text();
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N)) fail(key, expected, describe(n));
    for (int i = 0; i < N; ++i) {
      const double v = scalarNumber(key, n[i], expected);
      if (!r.contains(v)) fail(key, expected, n[i].Scalar());
      x(i) = v * scale;
    }
  }
  void pose(const char* key, Pose& p) {
    section(key, [&] {
      vector<3>("position_mm", p.t_m, kAny, kMm);
      vector<3>("rotation_deg", p.thetau_rad, kAny, kDeg);
    });
  }
  /** A length [m] set in mm by \p key, or by its former name \p alias_px in pixels of
   *  \p pixel_m; \p r bounds the value in mm. Both names are an error, unless one was set by
   *  --set: that one wins. */
  void length(const char* key, const char* alias_px, double& x, const Range& r, double pixel_m) {
    const YAML::Node n = get(key), alias = get(alias_px);
    bool use_key = bool(n), use_alias = bool(alias);
    if (use_key && use_alias) {  // --set of either name overrides the file's other name
      use_key = overridden_.count(joinPath(path_, key)) > 0;
      use_alias = overridden_.count(joinPath(path_, alias_px)) > 0;
      if (use_key == use_alias)
        fail(alias_px, std::string("only one of ") + key + " and " + alias_px + " (its former name)");
    }
    if (use_key) {
      number(key, x, r, kMm);
    } else if (use_alias) {
      const double v_px = scalarNumber(alias_px, alias, r.text() + " in mm once converted");
      const double v_mm = v_px * pixel_m / kMm;
      if (!r.contains(v_mm))
        fail(alias_px, std::string("a value whose length in mm (key ") + key + ") is " + r.text(), alias.Scalar());
      x = v_mm * kMm;
    }
  }
  /** A list of numbers, each \p r, whose size is one of \p sizes. */
  void list(const char* key, std::vector<double>& x, const Range& r, const std::vector<std::size_t>& sizes) {
    const YAML::Node n = get(key);
    if (!n) return;
    std::string expected = "a list of";
    for (std::size_t i = 0; i < sizes.size(); ++i) expected += (i ? " or " : " ") + std::to_string(sizes[i]);
    expected += " numbers, each " + r.text();
    if (!n.IsSequence() || std::find(sizes.begin(), sizes.end(), n.size()) == sizes.end())
      fail(key, expected, describe(n));
    x.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      const double v = scalarNumber(key, n[i], expected);
      if (!r.contains(v)) fail(key, expected, n[i].Scalar());
      x.push_back(v);
    }
  }

  /** A number that may be left unset (absent: nullopt). */
  void optionalNumber(const char* key, std::optional<double>& x, const Range& r, double scale = 1.0) {
    const YAML::Node n = get(key);
    if (!n) return;
    double v = 0;
    number(key, v, r, scale);
    x = v;
  }

  /** Whether the dotted key was given (in the file or by --set). */
  bool had(const std::string& dotted) const { return given_.count(dotted) > 0; }
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& got = "") const {
    throw InputError(where(joinPath(path_, key)), expected, got);
  }

 private:
  YAML::Node get(const char* key) {
    markRead(key);
    const YAML::Node n = nodes_.back()[key];
    if (!n.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    given_.insert(joinPath(path_, key));
    if (n.IsNull()) fail(key, "a value", "nothing");
    return n;
  }
  void markRead(const char* key) { read_.back().insert(key); }
  /** "--set KEY" when an override set this key, a key under it or above it; else "file: key". */
  std::string where(const std::string& dotted) const {
    for (const std::string& k : overridden_)
      if (k == dotted || k.rfind(dotted + ".", 0) == 0 || dotted.rfind(k + ".", 0) == 0) return "--set " + k;
    return file_ + ": " + dotted;
  }
  double scalarNumber(const char* key, const YAML::Node& n, const std::string& expected) const {
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(key, expected, describe(n));
    if (!std::isfinite(v)) fail(key, expected, n.Scalar());
    return v;
  }
  static std::string describe(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list of " + std::to_string(n.size());
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }
  void checkUnknownKeys() const {
    for (const auto& kv : nodes_.back()) {
      if (!kv.first.IsScalar())
        throw InputError(where(joinPath(path_, "?")), "keys that are plain names", "a key that is a list or mapping");
      const std::string key = kv.first.Scalar();
      if (!read_.back().count(key)) {
        std::string known;
        for (const auto& k : read_.back()) known += (known.empty() ? "" : ", ") + k;
        throw InputError(where(joinPath(path_, key)), "a known key (" + known + ")", "unknown key '" + key + "'");
      }
    }
  }

  std::string file_;
  std::set<std::string> overridden_;
  std::vector<YAML::Node> nodes_;
  std::vector<std::string> path_;
  std::vector<std::set<std::string>> read_;
  std::set<std::string> given_;
};

/** Writes the config structs as YAML in file units; the mirror of Reader. */
class Writer {
 public:
  Writer() { out_ << YAML::BeginMap; }
  std::string str() {
    out_ << YAML::EndMap;
    return std::string(out_.c_str()) + "\n";
  }
  template <class Body>
  void section(const char* key, Body body) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    body();
    out_ << YAML::EndMap;
  }
  void number(const char* key, double& x, const Range&, double scale = 1.0) {
    out_ << YAML::Key << key << YAML::Value << clean(x / scale);
  }
  /** Unset numbers are left out, so that the YAML reads back unset. */
  void optionalNumber(const char* key, std::optional<double>& x, const Range& r, double scale = 1.0) {
    if (x) number(key, *x, r, scale);
  }
  void integer(const char* key, int& x, int, int) { out_ << YAML::Key << key << YAML::Value << x; }
  void seed(const char* key, std::uint64_t& x) { out_ << YAML::Key << key << YAML::Value << x; }
  template <class E>
  void choice(const char* key, E& x) {
    std::string name = toString(x);
    text(key, name);
  }
  void text(const char* key, std::string& x) { out_ << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << x; }
  template <int N>
  void vector(const char* key, Eigen::Matrix<double, N, 1>& x, const Range&, double scale = 1.0) {
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < N; ++i) out_ << clean(x(i) / scale);
    out_ << YAML::EndSeq;
  }
  void pose(const char* key, Pose& p) {
    section(key, [&] {
      vector<3>("position_mm", p.t_m, kAny, kMm);
      vector<3>("rotation_deg", p.thetau_rad, kAny, kDeg);
    });
  }
  void length(const char* key, const char*, double& x, const Range& r, double) { number(key, x, r, kMm); }
  void list(const char* key, std::vector<double>& x, const Range&, const std::vector<std::size_t>&) {
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double v : x) out_ << clean(v);
    out_ << YAML::EndSeq;
  }

 private:
  /** Rounds away the last bits of a unit conversion (0.30000000000000004 → 0.3). */
  static double clean(double v) {
    std::ostringstream os;
    os.precision(12);
    os << v;
    return std::stod(os.str());
  }
  YAML::Emitter out_;
};

template <class Archive>
void describeObject(Archive& ar, ObjectConfig& c) {
  ar.choice("shape", c.shape);
  ar.template vector<3>("center_mm", c.center_m, kAny, kMm);
  ar.template vector<3>("semi_axes_mm", c.semi_axes_m, kPositive, kMm);
  ar.template vector<3>("rotation_deg", c.rotation_rad, kAny, kDeg);
  ar.number("egg_k", c.egg_k, closed(-0.9, 0.9));
  ar.integer("lobes", c.lobes, 2, 8);
  ar.number("lobe_amplitude", c.lobe_amplitude, closed(0.0, 0.6));
}

template <class Archive>
void describeModel(Archive& ar, ModelConfig& c) {
  ar.choice("kind", c.kind);
  ar.template vector<3>("center_mm", c.center_m, kAny, kMm);
  ar.template vector<3>("semi_axes_mm", c.semi_axes_m, kPositive, kMm);
  ar.template vector<3>("rotation_deg", c.rotation_rad, kAny, kDeg);
  ar.section("online", [&] {
    OnlineModelConfig& o = c.online;
    ar.number("forgetting_factor", o.forgetting_factor, {0.0, 1.0, true, false});
    ar.integer("max_keyframes", o.max_keyframes, 1, 10000);
    ar.integer("neighbours", o.neighbours, 1, 16);
    ar.number("neighbourhood_radius_mm", o.neighbourhood_radius_m, kPositive, kMm);
    ar.number("keyframe_motion_mm", o.keyframe_motion_m, kPositive, kMm);
    ar.number("min_excitation_mm", o.min_excitation_m, kPositive, kMm);
    ar.number("robust_threshold_mm", o.robust_threshold_m, kPositive, kMm);
    ar.integer("robust_iterations", o.robust_iterations, 0, 100);
    ar.number("slope_smoothing", o.slope_smoothing, closed(0.0, 1000.0));
    ar.number("excitation_mm", o.excitation_m, kNonNegative, kMm);
    ar.number("excitation_hz", o.excitation_hz, kPositive);
  });
  ar.section("refined", [&] {
    RefinedModelConfig& f = c.refined;
    ar.number("point_sd_mm", f.point_sd_m, kPositive, kMm);
    ar.number("centre_sd_mm", f.centre_sd_m, kPositive, kMm);
    ar.number("axes_sd_pct", f.axes_sd, kPositive, 0.01);
    ar.number("frame_spacing_mm", f.frame_spacing_m, kPositive, kMm);
    ar.integer("points_per_frame", f.points_per_frame, 1, 1024);
  });
}

template <class Archive>
void describeUltrasound(Archive& ar, UltrasoundConfig& c) {
  ar.number("center_frequency_mhz", c.center_frequency_hz, closed(0.5, 50.0), 1e6);
  ar.number("fractional_bandwidth", c.fractional_bandwidth, closed(0.1, 1.5));
  ar.number("lateral_fwhm_mm", c.lateral_fwhm_m, closed(0.05, 10.0), kMm);
  ar.number("elevation_fwhm_mm", c.elevation_fwhm_m, closed(0.05, 10.0), kMm);
  ar.number("speed_of_sound_m_s", c.speed_of_sound_m_s, closed(1000.0, 2000.0));
  ar.number("attenuation_db_cm_mhz", c.attenuation_db_cm_mhz, closed(0.0, 5.0));
  ar.number("tgc_compensation", c.tgc_compensation, closed(0.0, 1.0));
  ar.number("dynamic_range_db", c.dynamic_range_db, closed(10.0, 120.0));
  ar.number("display_top_db", c.display_top_db, closed(-60.0, 60.0));
  ar.number("background_echogenicity_db", c.background_echogenicity_db, closed(-120.0, 40.0));
  ar.number("object_echogenicity_db", c.object_echogenicity_db, closed(-120.0, 40.0));
  ar.number("shadow_db", c.shadow_db, closed(0.0, 60.0));
  ar.number("frame_noise_gray", c.frame_noise_gray, closed(0.0, 64.0));
}

template <class Archive>
void describeVolume(Archive& ar, VolumeConfig& c) {
  ar.choice("source", c.source);
  ar.text("path", c.path);
  ar.template vector<3>("min_mm", c.min_m, kAny, kMm);
  ar.template vector<3>("max_mm", c.max_m, kAny, kMm);
  ar.template vector<3>("voxel_mm", c.voxel_m, closed(0.005, 10.0), kMm);
  ar.template vector<2>("stack_pixel_mm", c.stack_pixel_m, closed(0.005, 10.0), kMm);
  ar.number("stack_spacing_mm", c.stack_spacing_m, closed(0.005, 50.0), kMm);
  ar.template vector<3>("stack_origin_mm", c.stack_origin_m, kAny, kMm);
  ar.text("cache_dir", c.cache_dir);
  ar.number("max_memory_mb", c.max_memory_mb, kPositive);
  ar.optionalNumber("window_min", c.window_min, kAny);
  ar.optionalNumber("window_max", c.window_max, kAny);
  ar.optionalNumber("sequence_spacing_mm", c.sequence_spacing_m, closed(0.005, 50.0), kMm);
  ar.text("sequence_transform", c.sequence_transform);
}

template <class Archive>
void describeImage(Archive& ar, ImageGeometry& c) {
  ar.integer("width_px", c.width, 16, 4096);
  ar.integer("height_px", c.height, 16, 4096);
  ar.number("pixel_mm", c.pixel_m, closed(0.005, 10.0), kMm);
}

template <class Archive>
void describeFaults(Archive& ar, FaultConfig& c) {
  ar.integer("drop_period", c.drop_period, 0, 1000000);
  ar.integer("drop_burst", c.drop_burst, 1, 1000000);
  ar.choice("drop_kind", c.drop_kind);
  ar.number("shadow_width_mm", c.shadow_width_m, kNonNegative, kMm);
  ar.number("shadow_db", c.shadow_db, closed(0.0, 120.0));
  ar.number("shadow_speed_mm_s", c.shadow_speed_m_s, kAny, kMm);
}

template <class Archive>
void describeServo(Archive& ar, ServoConfig& c) {
  ar.number("gain", c.gain, kPositive);
  ar.choice("interaction", c.interaction);
  ar.choice("features", c.features);
  ar.number("rate_hz", c.rate_hz, closed(0.1, 10000.0));
  ar.integer("max_iterations", c.max_iterations, 1, 10000000);
  ar.number("max_linear_speed_mm_s", c.max_linear_speed_m_s, kPositive, kMm);
  ar.number("max_angular_speed_deg_s", c.max_angular_speed_rad_s, kPositive, kDeg);
  ar.integer("latency_frames", c.latency_frames, 0, 100);
  ar.integer("max_held_frames", c.max_held_frames, 0, 1000000);
  ar.section("convergence", [&] {
    ConvergenceConfig& t = c.convergence;
    ar.number("xg_mm", t.xg_m, kPositive, kMm);
    ar.number("yg_mm", t.yg_m, kPositive, kMm);
    ar.number("alpha_deg", t.alpha_rad, kPositive, kDeg);
    ar.number("area_percent", t.area_fraction, kPositive, 0.01);
    ar.number("l1_mm", t.l1_m, kPositive, kMm);
    ar.number("skew", t.skew, kPositive);
    ar.integer("hold_frames", t.hold_frames, 1, 100000);
  });
  ar.section("plane_search", [&] {
    PlaneSearchConfig& t = c.plane_search;
    ar.choice("method", t.method);
    ar.number("speed_mm_s", t.speed_m_s, kPositive, kMm);
    ar.number("range_mm", t.range_m, kPositive, kMm);
    ar.number("min_ncc", t.min_ncc, closed(0.0, 1.0));
    ar.number("ncc_drop", t.ncc_drop, closed(0.0, 1.0));
    ar.number("tolerance_mm", t.tolerance_m, kPositive, kMm);
    ar.integer("mirror_hops", t.mirror_hops, 0, 3);
    ar.number("secant_gain", t.secant_gain, closed(0.0, 1.0));
    ar.integer("secant_frames", t.secant_frames, 1, 1000);
  });
  ar.choice("teach", c.teach);
  ar.text("desired_image", c.desired_image);
}

template <class Archive>
void describeIgtl(Archive& ar, IgtlConfig& c) {
  ar.text("image_device", c.image_device);
  ar.text("pose_device", c.pose_device);
  ar.text("target_device", c.target_device);
  ar.text("command_device", c.command_device);
  ar.text("control_device", c.control_device);
  ar.choice("pose_source", c.pose_source);
  ar.pose("image_to_probe", c.image_to_probe);
  ar.number("max_frame_age_ms", c.max_frame_age_s, kPositive, 1e-3);
}

template <class Archive>
void describeContour(Archive& ar, ContourConfig& c, double pixel_m) {
  ar.integer("harmonics", c.harmonics, 1, 64);
  ar.integer("samples", c.samples, 8, 4096);
  ar.choice("intensity", c.intensity);
  ar.number("dynamic_range_db", c.dynamic_range_db, closed(1.0, 120.0));
  ar.length("smoothing_mm", "smoothing_px", c.smoothing_m, closed(0.0, 10.0), pixel_m);
  ar.length("psf_sigma_mm", "psf_sigma_px", c.psf_sigma_m, closed(0.0, 10.0), pixel_m);
  ar.length("region_weight_mm", "region_weight_px", c.region_weight_m, closed(1e-3, 20.0), pixel_m);
  ar.number("length_weight", c.length_weight, kNonNegative);
  ar.number("curvature_weight", c.curvature_weight, kNonNegative);
  ar.number("area_weight", c.area_weight, kAny);
  ar.number("step", c.step, closed(1e-3, 100.0));
  ar.length("band_mm", "band_px", c.band_m, closed(0.05, 20.0), pixel_m);
  ar.integer("mean_harmonics", c.mean_harmonics, 0, 16);
  ar.integer("capture_mean_harmonics", c.capture_mean_harmonics, 0, 16);
  ar.integer("capture_harmonics", c.capture_harmonics, 0, 64);
  ar.length("capture_tolerance_mm", "capture_tolerance_px", c.capture_tolerance_m, kPositive, pixel_m);
  ar.number("capture_band_ratio", c.capture_band_ratio, closed(0.0, 10.0));
  ar.length("tolerance_mm", "tolerance_px", c.tolerance_m, kPositive, pixel_m);
  ar.integer("max_iterations", c.max_iterations, 1, 1000000);
  ar.choice("contrast", c.contrast);
  ar.number("min_contrast_db", c.min_contrast_db, kNonNegative);
  ar.number("min_edge_support", c.min_edge_support, closed(0.0, 1.0));
  ar.length("min_radius_mm", "min_radius_px", c.min_radius_m, closed(0.05, 200.0), pixel_m);
  ar.length("init_smoothing_mm", "init_smoothing_px", c.init_smoothing_m, closed(0.0, 10.0), pixel_m);
  ar.section("edge_fit", [&] {
    ar.choice("profile", c.edge_fit.profile);
    ar.integer("iterations", c.edge_fit.iterations, 0, 100);
    ar.length("sigma_mm", "sigma_px", c.edge_fit.sigma_m, closed(0.01, 4.0), pixel_m);
    ar.length("step_mm", "step_px", c.edge_fit.step_m, closed(0.005, 2.0), pixel_m);
    ar.number("noise_floor", c.edge_fit.noise_floor, closed(0.0, 100.0));
  });
  ar.list("teach_seed_px", c.teach_seed_px, kNonNegative, {0, 2, 3});
  ar.choice("start", c.start);
}

template <class Archive>
void describe(Archive& ar, Config& c) {
  ar.seed("seed", c.seed);
  ar.section("object", [&] { describeObject(ar, c.object); });
  ar.section("model", [&] { describeModel(ar, c.model); });
  ar.section("probe", [&] {
    ar.pose("desired", c.probe.desired);
    ar.pose("initial", c.probe.initial);
  });
  ar.section("image", [&] { describeImage(ar, c.image); });
  ar.section("ultrasound", [&] { describeUltrasound(ar, c.ultrasound); });
  ar.section("volume", [&] { describeVolume(ar, c.volume); });
  ar.section("servo", [&] { describeServo(ar, c.servo); });
  ar.section("faults", [&] { describeFaults(ar, c.faults); });
  ar.section("igtl", [&] { describeIgtl(ar, c.igtl); });
  ar.section("contour", [&] { describeContour(ar, c.contour, c.image.pixel_m); });
}

/** Sets root[k1][k2]...[kn] = value, creating mappings on the way. */
void setPath(YAML::Node node, const std::vector<std::string>& keys, std::size_t i, const YAML::Node& value,
             const std::string& argument) {
  if (i + 1 == keys.size()) {
    node[keys[i]] = value;
    return;
  }
  YAML::Node child = node[keys[i]];
  if (!child.IsDefined() || child.IsNull())
    node[keys[i]] = YAML::Node(YAML::NodeType::Map);
  else if (!child.IsMap())
    throw InputError(argument, "a key path through mappings ('" + keys[i] + "' holds a value, not keys)");
  setPath(node[keys[i]], keys, i + 1, value, argument);
}

std::set<std::string> applyOverrides(YAML::Node root, const std::vector<std::string>& overrides) {
  std::set<std::string> keys;
  for (const std::string& o : overrides) {
    const std::string argument = "--set " + o;
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError(argument, "KEY=VALUE with a dotted KEY");
    const std::string dotted = o.substr(0, eq);
    std::vector<std::string> parts;
    std::stringstream ss(dotted);
    for (std::string p; std::getline(ss, p, '.');) {
      if (p.empty()) throw InputError(argument, "KEY=VALUE with a dotted KEY such as servo.gain");
      parts.push_back(p);
    }
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw InputError(argument, "a VALUE in YAML syntax", e.msg);
    }
    setPath(root, parts, 0, value, argument);
    keys.insert(dotted);
  }
  return keys;
}

void validate(const Config& c, const Reader& r) {
  if (c.model.kind == ModelKind::ellipsoid || c.model.kind == ModelKind::refined)
    for (const char* key : {"center_mm", "semi_axes_mm"})
      if (!r.had(std::string("model.") + key))
        r.fail("model." + std::string(key),
               std::string("a value: model.kind ") + toString(c.model.kind) + " needs the estimated ellipsoid");
  for (int i = 0; i < 3; ++i)
    if (!(c.volume.max_m(i) > c.volume.min_m(i)))
      r.fail("volume.max_mm", "each component greater than volume.min_mm's");
  if (c.model.kind == ModelKind::ground_truth && c.volume.source != VolumeSource::synthetic)
    r.fail("model.kind",
           std::string("ellipsoid, refined or online with volume.source ") + toString(c.volume.source) +
               " (ground_truth takes the normals of the simulated object: volume.source synthetic only)",
           toString(c.model.kind));
  if (c.servo.interaction != InteractionKind::current && c.model.kind == ModelKind::online)
    r.fail("servo.interaction",
           "current with model.kind online (L* at the desired pose is not known before the "
           "online estimate has seen the probe move)",
           toString(c.servo.interaction));
  if (c.contour.teach_seed_px.size() == 3 && !(c.contour.teach_seed_px[2] > 0))
    r.fail("contour.teach_seed_px", "[u, v] or [u, v, r] with a radius r > 0 px",
           std::to_string(c.contour.teach_seed_px[2]));
  if (c.contour.start == ContourStart::seed && c.contour.teach_seed_px.empty())
    r.fail("contour.start", "automatic when contour.teach_seed_px is [] (seed starts from that seed's circle)",
           toString(c.contour.start));
  if (c.contour.samples < 4 * c.contour.harmonics)  // PolarContour's Fourier projection needs N ≥ 4h
    r.fail("contour.samples", "at least 4 × contour.harmonics = " + std::to_string(4 * c.contour.harmonics),
           std::to_string(c.contour.samples));
  if (c.volume.window_min && c.volume.window_max && !(*c.volume.window_max > *c.volume.window_min))
    r.fail("volume.window_max", "a value greater than volume.window_min = " + std::to_string(*c.volume.window_min),
           std::to_string(*c.volume.window_max));
  if (c.volume.sequence_transform.empty() || c.volume.sequence_transform.find_first_of(" \t=") != std::string::npos)
    r.fail("volume.sequence_transform",
           "a transform name without blanks (ImageToReference: the field "
           "Seq_Frame####_ImageToReferenceTransform)",
           "'" + c.volume.sequence_transform + "'");
  if (c.volume.source != VolumeSource::synthetic && c.volume.path.empty())
    r.fail("volume.path", std::string("the file or folder to load when volume.source is ") + toString(c.volume.source));
}

}  // namespace

ContourParameters ContourConfig::inPixels(double pixel_m) const {
  ContourParameters p;
  p.harmonics = harmonics;
  p.samples = samples;
  p.intensity = intensity;
  p.dynamic_range_db = dynamic_range_db;
  p.smoothing_px = smoothing_m / pixel_m;
  p.psf_sigma_px = psf_sigma_m / pixel_m;
  p.region_weight_px = region_weight_m / pixel_m;
  p.length_weight = length_weight;
  p.curvature_weight = curvature_weight;
  p.area_weight = area_weight;
  p.step = step;
  p.band_px = band_m / pixel_m;
  p.mean_harmonics = mean_harmonics;
  p.capture_mean_harmonics = capture_mean_harmonics;
  p.capture_harmonics = capture_harmonics;
  p.capture_tolerance_px = capture_tolerance_m / pixel_m;
  p.capture_band_ratio = capture_band_ratio;
  p.tolerance_px = tolerance_m / pixel_m;
  p.max_iterations = max_iterations;
  p.contrast = contrast;
  p.min_contrast_db = min_contrast_db;
  p.min_edge_support = min_edge_support;
  p.min_radius_px = min_radius_m / pixel_m;
  p.init_smoothing_px = init_smoothing_m / pixel_m;
  p.edge_fit.profile = edge_fit.profile;
  p.edge_fit.iterations = edge_fit.iterations;
  p.edge_fit.sigma_px = edge_fit.sigma_m / pixel_m;
  // Samples closer than half a pixel read the same bilinear data again.
  p.edge_fit.step_px = std::max(edge_fit.step_m / pixel_m, kMinEdgeStepPx);
  p.edge_fit.noise_floor = edge_fit.noise_floor;
  p.edge_fit.band_px = p.band_px;
  return p;
}

std::string defaultConfigPath() { return (dataDir() / "config" / "egg_simulation.yaml").string(); }

Config loadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "an existing YAML config file", "no such file");
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return loadConfigText(text, path, overrides);
}

Config loadConfigText(const std::string& yaml, const std::string& name, const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(name, "valid YAML", "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(name, "a YAML mapping of config keys at the top level");
  const std::set<std::string> overridden = applyOverrides(root, overrides);
  Config config;
  config.source_file = name;
  Reader reader(root, name, overridden);
  try {
    describe(reader, config);
    reader.finish();
  } catch (const YAML::Exception& e) {
    throw InputError(name, "a config of the documented keys", "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  validate(config, reader);
  return config;
}

std::string toYaml(const Config& config) {
  Config c = config;
  Writer w;
  describe(w, c);
  return w.str();
}

std::string volumeKeyYaml(const Config& config) {
  Config c = config;
  Writer w;
  w.seed("seed", c.seed);
  w.section("object", [&] { describeObject(w, c.object); });
  w.section("ultrasound", [&] {
    UltrasoundConfig u = c.ultrasound;
    u.frame_noise_gray = 0;  // per-frame noise is applied when slicing, not stored
    describeUltrasound(w, u);
  });
  w.section("volume", [&] {
    w.vector<3>("min_mm", c.volume.min_m, kAny, kMm);
    w.vector<3>("max_mm", c.volume.max_m, kAny, kMm);
    w.vector<3>("voxel_mm", c.volume.voxel_m, kAny, kMm);
  });
  return w.str();
}

}  // namespace usvs
