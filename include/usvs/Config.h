#pragma once
/** \file Config.h
 *  The immutable configuration of a run, read from YAML (../shared/contract.md).
 *  Files are for people: millimetres and degrees, the unit in the key name. The
 *  structs hold SI values (m, rad, s); conversion happens here and only here. */
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "usvs/ImageGeometry.h"
#include "usvs/Pose.h"

namespace usvs {

/** \name The config's choices
 *  Each key with a fixed set of values is parsed once, in loadConfig(), into one of these
 *  enums; ChoiceNames<E>::names spells the values in the enum's order, as the YAML files do.
 *  @{ */
enum class ShapeKind { ellipsoid, egg, lobed };                         ///< object.shape
enum class ModelKind { ellipsoid, online, ground_truth, refined };      ///< model.kind
enum class VolumeSource { synthetic, png_stack, mhd, file, sequence };  ///< volume.source
enum class InteractionKind { current, desired, mean };                  ///< servo.interaction
enum class DropKind { black, frozen };                                  ///< faults.drop_kind
enum class IntensityKind { power, envelope, log };                      ///< contour.intensity
enum class ContrastKind { automatic, dark, bright };                    ///< contour.contrast ("auto" in files)
enum class TeachKind { on_command, first_frame };                       ///< servo.teach
enum class PoseSource { image, transform };                             ///< igtl.pose_source
enum class ContourStart { automatic, seed };                            ///< contour.start
enum class FeatureSet { five, six };                                    ///< servo.features
enum class PlaneSearchKind { none, ncc };                               ///< servo.plane_search.method
enum class EdgeProfile { erf, rank };                                   ///< contour.edge_fit.profile

template <class E>
struct ChoiceNames;
template <>
struct ChoiceNames<ShapeKind> {
  static constexpr std::array<const char*, 3> names{"ellipsoid", "egg", "lobed"};
};
template <>
struct ChoiceNames<ModelKind> {
  static constexpr std::array<const char*, 4> names{"ellipsoid", "online", "ground_truth", "refined"};
};
template <>
struct ChoiceNames<VolumeSource> {
  static constexpr std::array<const char*, 5> names{"synthetic", "png_stack", "mhd", "file", "sequence"};
};
template <>
struct ChoiceNames<InteractionKind> {
  static constexpr std::array<const char*, 3> names{"current", "desired", "mean"};
};
template <>
struct ChoiceNames<DropKind> {
  static constexpr std::array<const char*, 2> names{"black", "frozen"};
};
template <>
struct ChoiceNames<FeatureSet> {
  static constexpr std::array<const char*, 2> names{"five", "six"};
};
template <>
struct ChoiceNames<PlaneSearchKind> {
  static constexpr std::array<const char*, 2> names{"none", "ncc"};
};
template <>
struct ChoiceNames<EdgeProfile> {
  static constexpr std::array<const char*, 2> names{"erf", "rank"};
};
template <>
struct ChoiceNames<ContourStart> {
  static constexpr std::array<const char*, 2> names{"automatic", "seed"};
};
template <>
struct ChoiceNames<IntensityKind> {
  static constexpr std::array<const char*, 3> names{"power", "envelope", "log"};
};
template <>
struct ChoiceNames<ContrastKind> {
  static constexpr std::array<const char*, 3> names{"auto", "dark", "bright"};
};

template <>
struct ChoiceNames<TeachKind> {
  static constexpr std::array<const char*, 2> names{"on_command", "first_frame"};
};
template <>
struct ChoiceNames<PoseSource> {
  static constexpr std::array<const char*, 2> names{"image", "transform"};
};

/** The name of a choice as config files spell it. */
template <class E, std::size_t N = ChoiceNames<E>::names.size()>
const char* toString(E choice) {
  return ChoiceNames<E>::names[static_cast<std::size_t>(choice)];
}
/** @} */

/** The true object in the simulated volume (world frame). */
struct ObjectConfig {
  ShapeKind shape = ShapeKind::egg;                        ///< ellipsoid | egg | lobed
  Eigen::Vector3d center_m{0.0, 0.040, 0.0};               ///< key center_mm
  Eigen::Vector3d semi_axes_m{0.020, 0.012, 0.010};        ///< key semi_axes_mm: a, b, c
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();  ///< key rotation_deg: θu of the object axes
  double egg_k = 0.25;                                     ///< egg: (y'/b)² + (z'/c)² ≤ (1 − (x'/a)²)(1 + k·x'/a)²
  int lobes = 3;                                           ///< lobed: number of lobes around z'
  double lobe_amplitude = 0.25;                            ///< lobed: relative radial modulation, in [0, 0.6]
};

/** Parameters of the online normal estimate (OnlineNormalModel.h gives the equations), and
 *  of the excitation that the loop adds while directions are still on the fallback. */
struct OnlineModelConfig {
  double forgetting_factor = 0.95;       ///< λ of (4), in (0, 1]: weight of a key frame relative to the next
  int max_keyframes = 40;                ///< key frames kept: 4 mm of elevation travel at δ_kf, λ^40 ≈ 0.13
  int neighbours = 2;                    ///< k of (2): samples on each side of the nearest point, ≥ 1
  double neighbourhood_radius_m = 5e-3;  ///< r of (2) [m]: support of the spatial kernel
  double keyframe_motion_m = 0.1e-3;     ///< δ_kf of (8) [m]
  double min_excitation_m = 0.3e-3;      ///< E_min of (7) [m]
  double robust_threshold_m = 0.2e-3;    ///< δ of (4) [m], Huber's threshold on the residual along e_m
  int robust_iterations = 3;             ///< reweighting passes of (4) after the least-squares one, ≥ 0
  double slope_smoothing = 8.0;  ///< s of (9) [contour samples]: σ of the Gaussian over the directions (0: none)
  double excitation_m = 1e-3;    ///< key excitation_mm: amplitude of the elevation dither while on the fallback
  double excitation_hz = 0.5;    ///< its frequency
};

/** The ellipsoid refined online (EllipsoidFit.h: the deviations of (R1); RefinedEllipsoidModel.h:
 *  which contour points it takes). */
struct RefinedModelConfig {
  double point_sd_m = 0.3e-3;       ///< σ_P [m]: the contour points' scatter about the surface
  double centre_sd_m = 3e-3;        ///< σ_c [m]: how far off the model's centre may be
  double axes_sd = 0.2;             ///< key axes_sd_pct: how far off its semi-axes (and so its axes) may be
  double frame_spacing_m = 0.5e-3;  ///< a frame's contour joins this far [m] (RMS) from the last one's plane
  int points_per_frame = 16;        ///< of a joining contour's points
};

/** Where the interaction matrix takes its surface normals from. */
struct ModelConfig {
  /** ellipsoid (the estimated ellipsoid below) | online (estimated from the loop's own contours,
   *  OnlineNormalModel.h) | ground_truth (the simulated object's true normals, TrueSurfaceNormals:
   *  the exact model, a reference for the others; volume.source synthetic only) | refined (the
   *  estimated ellipsoid below refitted online to the loop's contours, RefinedEllipsoidModel.h). */
  ModelKind kind = ModelKind::ellipsoid;
  Eigen::Vector3d center_m{0.0, 0.040, 0.0};               ///< key center_mm
  Eigen::Vector3d semi_axes_m{0.020, 0.012, 0.010};        ///< key semi_axes_mm
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();  ///< key rotation_deg
  OnlineModelConfig online;                                ///< kind online only
  RefinedModelConfig refined;                              ///< kind refined only
};

/** Desired (teach-by-showing) and initial probe poses in the world frame. */
struct ProbeConfig {
  Pose desired;
  Pose initial;
};

/** Convolution-model B-mode simulator parameters (../shared/method.md, last section). */
struct UltrasoundConfig {
  double center_frequency_hz = 7.5e6;  ///< key center_frequency_mhz
  double fractional_bandwidth = 0.6;   ///< −6 dB bandwidth / centre frequency
  double lateral_fwhm_m = 0.5e-3;      ///< key lateral_fwhm_mm: −6 dB width of the lateral PSF
  double elevation_fwhm_m = 1.0e-3;    ///< key elevation_fwhm_mm
  double speed_of_sound_m_s = 1540.0;
  double attenuation_db_cm_mhz = 0.5;       ///< one-way attenuation slope
  double tgc_compensation = 0.9;            ///< fraction of the round-trip attenuation undone by TGC, [0, 1]
  double dynamic_range_db = 50.0;           ///< log-compression range mapped onto 0..255
  double display_top_db = 18.0;             ///< white level, dB above the RMS echo of 0 dB tissue
  double background_echogenicity_db = 0.0;  ///< medium around the object (≤ −60: anechoic water)
  double object_echogenicity_db = -12.0;    ///< inside the object
  double shadow_db = 0.0;                   ///< extra attenuation behind the object along depth (0: off)
  double frame_noise_gray = 3.0;            ///< per-frame acquisition noise std [grey levels] (0: off)
};

/** The B-mode volume: synthetic (built and cached) or loaded from files. */
struct VolumeConfig {
  /** synthetic | png_stack | file (any volume file ITK reads; mhd: the same) | sequence (a PLUS
   *  sequence metafile, reconstructed once and cached) */
  VolumeSource source = VolumeSource::synthetic;
  std::string path;                            ///< file, mhd, sequence: the file; png_stack: folder of PNG slices
  Eigen::Vector3d min_m{-0.035, 0.0, -0.025};  ///< key min_mm: synthetic extent, world frame
  Eigen::Vector3d max_m{0.035, 0.066, 0.025};  ///< key max_mm
  Eigen::Vector3d voxel_m{0.15e-3, 0.05e-3, 0.3e-3};         ///< key voxel_mm: synthetic voxel size (x, y, z)
  Eigen::Vector2d stack_pixel_m{0.2e-3, 0.2e-3};             ///< key stack_pixel_mm: png_stack column, row size
  double stack_spacing_m = 0.5e-3;                           ///< key stack_spacing_mm: png_stack slice spacing (z)
  Eigen::Vector3d stack_origin_m = Eigen::Vector3d::Zero();  ///< key stack_origin_mm: first pixel of first slice
  std::string cache_dir = ".usvs_cache";                     ///< synthetic volumes are cached here, keyed by parameters
  double max_memory_mb = 2048.0;                             ///< volumes larger than this are refused before allocation
  /** Keys window_min, window_max: the voxel values mapped to grey 0 and 255 when a file's voxels
   *  are not 8-bit unsigned (unset: the data's minimum, maximum). */
  std::optional<double> window_min, window_max;
  /** Key sequence_spacing_mm: the voxel size of a reconstructed sequence (unset: the frames'
   *  pixel size). */
  std::optional<double> sequence_spacing_m;
  std::string sequence_transform = "ImageToReference";  ///< the sequence's Seq_Frame####_<NAME>Transform
};

/** When the loop counts as converged: every |s_i − s*_i| below its tolerance for
 *  hold_frames consecutive frames (the area's tolerance is relative to a*). */
struct ConvergenceConfig {
  double xg_m = 0.1e-3;                 ///< key xg_mm
  double yg_m = 0.1e-3;                 ///< key yg_mm
  double alpha_rad = 0.5 * M_PI / 180;  ///< key alpha_deg
  double area_fraction = 0.01;          ///< key area_percent
  double l1_m = 0.1e-3;                 ///< key l1_mm
  double skew = 1e-4;                   ///< key skew: of the sixth feature ς [1] (egg: ς* = 0.0028), servo.features six
  int hold_frames = 10;
};

/** The search for the learned plane along the five features' free motion (PlaneSearch.h). */
struct PlaneSearchConfig {
  /** none: converged when the five features are | ncc: then sweep their free motion for the pose
   *  whose B-scan correlates best with the taught one (needs servo.features five). */
  PlaneSearchKind method = PlaneSearchKind::none;
  double speed_m_s = 0.5e-3;     ///< key speed_mm_s: ‖D σ̇ n‖ of the sweep (PlaneSearch.h, S1)
  double range_m = 20e-3;        ///< key range_mm: the sweep's extent |σ| on each side of where the five converged
  double min_ncc = 0.3;          ///< a peak of ρ below this is not the taught plane
  double ncc_drop = 0.1;         ///< ρ must fall by this on both sides of a peak for it to be one
  double tolerance_m = 0.01e-3;  ///< key tolerance_mm: |σ − σ_peak| at which the return to the peak ends
  /** Mirror twins of where the five converged to try after a sweep without a peak (PlaneSearch.h,
   *  S3), of those that the normals' model's planes of symmetry give (none for model.kind online);
   *  0: none. */
  int mirror_hops = 0;
  /** β of the secant correction of L during the sweep (SecantUpdate.h, B1), in 0..1; 0: none. */
  double secant_gain = 0;
  int secant_frames = 10;  ///< K of (B1): the frames between the two ends of a secant
};

/** The number of features of \p set: 5 or 6. */
inline int featureCount(FeatureSet set) { return set == FeatureSet::six ? 6 : 5; }

/** Visual servoing loop parameters. */
struct ServoConfig {
  double gain = 0.3;  ///< λ of v = −λ L̂⁺ (s − s*) [1/s]
  /** L̂ of the law, as vpServo's interaction-matrix types: current L(s) (the paper's law) |
   *  desired L* = L(s*), constant | mean (L + L*)/2. desired and mean need model.kind ellipsoid. */
  InteractionKind interaction = InteractionKind::current;
  /** The features of the law: five (xg, yg, α, a, l1), the paper's, one degree of freedom
   *  left free | six, with the skew invariant ς (docs/sixth_feature.md). */
  FeatureSet features = FeatureSet::five;
  double rate_hz = 25.0;  ///< control and image rate
  int max_iterations = 2000;
  double max_linear_speed_m_s = 10e-3;               ///< key max_linear_speed_mm_s: the screw is scaled down to it
  double max_angular_speed_rad_s = 10 * M_PI / 180;  ///< key max_angular_speed_deg_s
  int latency_frames = 0;   ///< frames between an image and the command computed from it reaching the robot
  int max_held_frames = 5;  ///< consecutive dropped (black or frozen) frames held with zero velocity before stopping
  ConvergenceConfig convergence;
  PlaneSearchConfig plane_search;
  /** When `usvs run --igtl` learns s*: on_command (the server's `teach`, then `start`) |
   *  first_frame (the first frame, servo from the next); ignored when desired_image is set. */
  TeachKind teach = TeachKind::on_command;
  /** A saved desired B-scan (8-bit PNG of the image section's size) that `usvs run --igtl`
   *  learns s* from, with contour.teach_seed_px, servoing from the first frame. Empty: none. */
  std::string desired_image;
};

/** OpenIGTLink (../shared/contract.md, "OpenIGTLink"; docs/igtl.md): device names, where the
 *  pose comes from, and the watchdog on the frames' age. */
struct IgtlConfig {
  std::string image_device = "Image_Reference";          ///< IMAGE, server → usvs
  std::string pose_device = "ProbeToReference";          ///< TRANSFORM, server → usvs (pose_source transform)
  std::string target_device = "ProbeToReferenceTarget";  ///< TRANSFORM, usvs → server: the target pose
  std::string command_device = "UsvsCommand";            ///< STRING, usvs → server: the command as JSON
  std::string control_device = "UsvsControl";            ///< STRING, server → usvs: teach, start
  PoseSource pose_source = PoseSource::image;            ///< image (its matrix and image_to_probe) | transform
  /** Key image_to_probe: the calibration, the image frame of OpenIGTLink (the IMAGE matrix's
   *  frame, origin at the image centre) in the probe frame; identity by default, and then the
   *  probe pose is the IMAGE matrix converted as docs/igtl.md writes (IgtlImage.h). */
  Pose image_to_probe;
  double max_frame_age_s = 0.5;  ///< key max_frame_age_ms: an older frame stops the run stale_frame
};

/** Faults injected into the acquisition, for robustness tests; all off by default. */
struct FaultConfig {
  int drop_period = 0;                   ///< every drop_period-th frame starts a drop (0: none)
  int drop_burst = 1;                    ///< consecutive frames lost per drop
  DropKind drop_kind = DropKind::black;  ///< black (no signal) | frozen (the previous frame again)
  double shadow_width_m = 0;       ///< key shadow_width_mm: a shadow band sweeping laterally across the image (0: none)
  double shadow_db = 20;           ///< attenuation inside the band
  double shadow_speed_m_s = 2e-3;  ///< key shadow_speed_mm_s: lateral speed of the band, from the left edge
};

/** The least spacing of the edge fit's samples along a ray [px]: half a pixel. */
constexpr double kMinEdgeStepPx = 0.5;

/** The least-squares edge fit that refines the converged contour on the unsmoothed
 *  intensity (PolarContour.h, eq. E), in pixels of the B-scan it runs on. */
struct EdgeFitParameters {
  EdgeProfile profile = EdgeProfile::erf;  ///< erf: the intensity's profile (eq. E) | rank: its ranks' (eq. E_r)
  int iterations = 3;                      ///< Gauss–Newton iterations after each convergence (0: no edge fit)
  double sigma_px = 0.7;                   ///< σ_e of the erf edge profile the fit matches [px]
  double step_px = 0.5;                    ///< spacing of the samples t_k along each ray [px]
  double noise_floor = 1.5;                ///< erf: ε, weights 1/(|μ| + ε|c_out − c_in|)², in units of the contrast
  double band_px = 8.0;                    ///< rank: the width of the two bands, and their gap from the curve [px]
};

/** The polar Fourier active contour (paper eqs. 4–7, PolarContour.h) and its preprocessing
 *  (Preprocessing.h) for B-scans of one pixel size: every length in pixels. Made from the
 *  config by ContourConfig::inPixels(); the defaults are those of ContourConfig at 0.2 mm
 *  pixels. The weights of E_int multiply the Fourier coefficients per step: no unit. */
struct ContourParameters {
  int harmonics = 8;  ///< h: ρ(u) = q0 + Σ_{k=1..h} q_k cos ku + q_{k+h} sin ku
  int samples = 64;   ///< N: contour samples of the Fourier projection of the force (≥ 4h)
  IntensityKind intensity =
      IntensityKind::power;        ///< image the region force acts on: power | envelope | log (grey levels)
  double dynamic_range_db = 50.0;  ///< log compression of the grey levels, undone for power and envelope [dB]
  double smoothing_px = 2.0;       ///< σ of the Gaussian smoothing of the intensity [px]
  double psf_sigma_px =
      0.55;  ///< σ of the image's own blur of the power, |PSF|² in-plane (RMS of lateral and axial) [px]
  double region_weight_px = 3.0;      ///< w: radial speed of the region force at full contrast [px per step]
  double length_weight = 1e-4;        ///< α_s of E_int (length, eq. 5) [per step]
  double curvature_weight = 1e-5;     ///< β_s of E_int (curvature, eq. 5) [per step]
  double area_weight = 0.0;           ///< λ_a of the area term λ_a·S (> 0 shrinks, a balloon) [per step]
  double step = 1.0;                  ///< τ of the semi-implicit step (C/τ + K) q⁺ = (C/τ) q + Q(q)
  double band_px = 8.0;               ///< width of the bands of the region means, and of the edge probe [px]
  int mean_harmonics = 2;             ///< L: harmonics of the angular fit of the local means c_in(θ), c_out(θ)
  int capture_mean_harmonics = 2;     ///< L_c: of c_out(θ)'s fit in the capture phase, at most L
  int capture_harmonics = 3;          ///< cold start: harmonics the capture phase (global means) moves
  double capture_tolerance_px = 0.1;  ///< cold start: the capture phase stops below this RMS motion [px]
  double capture_band_ratio = 0.0;    ///< cold start: capture band of c_out, max(band_px, this × q0) wide [1]
  double tolerance_px = 0.02;         ///< converged when the RMS radial motion of a step is below this [px]
  int max_iterations = 300;           ///< steps before giving up (status not_converged)
  ContrastKind contrast = ContrastKind::automatic;  ///< object vs surroundings: auto | dark | bright
  double min_contrast_db = 3.0;                     ///< failure below this inside/outside contrast [dB]
  double min_edge_support = 0.7;   ///< failure when fewer contour samples see a local edge of the right sign
  double min_radius_px = 4.0;      ///< failure (collapsed) below this mean radius [px]
  double init_smoothing_px = 4.0;  ///< σ of the smoothing before the automatic (Otsu) initialisation [px]
  EdgeFitParameters edge_fit;
};

/** The config's edge fit (key contour.edge_fit), its length in metres. */
struct EdgeFitConfig {
  EdgeProfile profile = EdgeProfile::erf;  ///< erf | rank (EdgeFit.h)
  int iterations = 3;                      ///< Gauss–Newton iterations after each convergence (0: no edge fit)
  double sigma_m = 0.14 * 1e-3;            ///< key sigma_mm: σ_e of the erf edge profile the fit matches
  double step_m = 0.1 * 1e-3;              ///< key step_mm: spacing of the samples along each ray (≥ kMinEdgeStepPx)
  double noise_floor = 1.5;                ///< ε: weights 1/(|μ| + ε|c_out − c_in|)², in units of the contrast
};

/** The config's contour (key contour): ContourParameters with every length in metres (keys
 *  `_mm`; the former `_px` keys load as aliases, converted with image.pixel_mm), so that one
 *  config serves B-scans of any pixel size. Defaults are written as the reader computes them
 *  (mm × 1e-3), so that config.yaml repeats a run bit for bit. */
struct ContourConfig {
  int harmonics = 8;                                ///< h
  int samples = 64;                                 ///< N (≥ 4h)
  IntensityKind intensity = IntensityKind::power;   ///< power | envelope | log
  double dynamic_range_db = 50.0;                   ///< of the grey levels' log compression [dB]
  double smoothing_m = 0.4 * 1e-3;                  ///< key smoothing_mm
  double psf_sigma_m = 0.11 * 1e-3;                 ///< key psf_sigma_mm
  double region_weight_m = 0.6 * 1e-3;              ///< key region_weight_mm [per step]
  double length_weight = 1e-4;                      ///< α_s [per step]
  double curvature_weight = 1e-5;                   ///< β_s [per step]
  double area_weight = 0.0;                         ///< λ_a [per step]
  double step = 1.0;                                ///< τ
  double band_m = 1.6 * 1e-3;                       ///< key band_mm
  int mean_harmonics = 2;                           ///< L
  int capture_mean_harmonics = 2;                   ///< L_c, of the capture phase's c_out
  int capture_harmonics = 3;                        ///< of the capture phase
  double capture_tolerance_m = 0.02 * 1e-3;         ///< key capture_tolerance_mm
  double capture_band_ratio = 0.0;                  ///< of the capture phase's outside band to the mean radius
  double tolerance_m = 0.004 * 1e-3;                ///< key tolerance_mm
  int max_iterations = 300;                         ///< steps before not_converged
  ContrastKind contrast = ContrastKind::automatic;  ///< auto | dark | bright
  double min_contrast_db = 3.0;                     ///< [dB]
  double min_edge_support = 0.7;                    ///< fraction of the samples
  double min_radius_m = 0.8 * 1e-3;                 ///< key min_radius_mm
  double init_smoothing_m = 0.8 * 1e-3;             ///< key init_smoothing_mm
  EdgeFitConfig edge_fit;
  /** Key teach_seed_px: the seed at probe.desired as a click gives it, [u, v] or [u, v, r]
   *  [px of the desired B-scan]; empty: the automatic initial circle. */
  std::vector<double> teach_seed_px;
  /** Key start: where the contour of the first frame after teaching starts: automatic (the
   *  automatic initial circle) or seed (the circle of teach_seed_px, as a click at the same
   *  place of the first image gives it; for objects the automatic circle misses, as in real
   *  tissue, and starts near the desired pose). */
  ContourStart start = ContourStart::automatic;

  /** The contour's parameters for B-scans of \p pixel_m [m] square pixels. */
  ContourParameters inPixels(double pixel_m) const;
};

/** The whole configuration of one run. */
struct Config {
  std::uint64_t seed = 1;
  ObjectConfig object;
  ModelConfig model;
  ProbeConfig probe;
  ImageGeometry image;
  UltrasoundConfig ultrasound;
  VolumeConfig volume;
  ServoConfig servo;
  ContourConfig contour;
  FaultConfig faults;
  IgtlConfig igtl;

  /** Where the values came from (for messages): the file, and the keys set by --set. */
  std::string source_file;
};

/** The default config of every command: dataDir()/config/egg_simulation.yaml, i.e. that of
 *  the installed share folder or of the source tree (DataPaths.h gives the rule).
 *  \throws InputError when no data folder is found. */
std::string defaultConfigPath();

/** Loads a config: the built-in defaults, overlaid with the YAML file \p path, then with
 *  each "dotted.key=yaml-value" of \p overrides (the --set options), then validated.
 *  \throws InputError naming the file, the key and what was expected, for a missing or
 *  malformed file, an unknown key, a wrong type or an out-of-range value. */
Config loadConfig(const std::string& path, const std::vector<std::string>& overrides = {});

/** loadConfig() from YAML text; \p name stands for the file in messages. */
Config loadConfigText(const std::string& yaml, const std::string& name, const std::vector<std::string>& overrides = {});

/** The full config as YAML in file units (mm, deg), every key present: what config.yaml holds. */
std::string toYaml(const Config& config);

/** YAML of the parameters that determine a synthetic volume (seed, object, ultrasound
 *  and volume geometry): equal text, equal volume. The cache key is its hash. */
std::string volumeKeyYaml(const Config& config);

}  // namespace usvs
