# The paper's simulation (Mebarki, Krupa, Collewet, MICCAI 2008, Fig. 2): an egg-shaped
# hypoechoic object in speckled tissue, an ellipsoid model fitted roughly to it,
# lambda = 0.3 at 25 Hz, a large initial error. The default of every usvs command.
# Units are in the key names (mm, deg, MHz, dB); rotations are theta-u vectors.
# World frame = volume frame; probe frame: x lateral, y depth, z elevation.

seed: 1                       # seeds the speckle and the per-frame acquisition noise

object:                       # the true object (ground truth: imaged; its normals behind L only with model.kind ground_truth)
  shape: egg                  # ellipsoid | egg | lobed
  center_mm: [0, 40, 0]
  semi_axes_mm: [20, 12, 10]  # a, b, c along the object's x', y', z'
  rotation_deg: [0, 0, 0]     # theta-u of the object axes in the world frame
  egg_k: 0.25                 # egg asymmetry: (y'/b)^2 + (z'/c)^2 <= (1 - (x'/a)^2)(1 + k x'/a)^2
  lobes: 3                    # lobed only: lobes around z'
  lobe_amplitude: 0.25        # lobed only: relative radial modulation, 0..0.6

model:                        # the estimated (pre-operative) ellipsoid behind L's normals
  kind: ellipsoid             # ellipsoid | refined (this ellipsoid refitted online to the contours) | online |
                              # ground_truth (the simulated object's true normals: the exact model, a
                              # reference; volume.source synthetic only)
  center_mm: [1, 39, 0.5]     # fitted roughly: off by about 1 mm
  semi_axes_mm: [21, 12.5, 10.5]
  rotation_deg: [0, 0, 3]
  online:                     # kind online: normals estimated from successive contours and probe poses
    forgetting_factor: 0.95   # weight of a key frame relative to the next
    max_keyframes: 40         # key frames kept
    neighbours: 2             # contour samples on each side used in a direction's local fit
    neighbourhood_radius_mm: 5     # support of the spatial kernel of the local fit
    keyframe_motion_mm: 0.1        # out-of-plane motion that makes a frame a new key frame
    min_excitation_mm: 0.3         # below this spread in elevation a direction keeps the fallback normal (nz = 0)
    robust_threshold_mm: 0.2       # Huber threshold on the fit residual
    robust_iterations: 3
    slope_smoothing: 8        # sigma [contour samples] of the Gaussian that smooths the slopes over the directions (0: none)
    excitation_mm: 1          # elevation dither added to the command while directions are on the fallback:
                              # from rest to 2x this and back, on the side where the section's area grows
    excitation_hz: 0.5
  refined:                    # kind refined: the ellipsoid above is the prior of a fit to the contours seen
    point_sd_mm: 0.3          # scatter of the contour points about the surface
    centre_sd_mm: 3           # how far off the prior's centre may be
    axes_sd_pct: 20           # how far off its semi-axes (and so its axes' directions) may be
    frame_spacing_mm: 0.5     # a frame's contour joins the points this far (RMS) from the last one's plane
    points_per_frame: 16      # of a joining contour's points

probe:                        # world-frame poses of the probe (origin: middle of the transducer face)
  desired: {position_mm: [0, 12, 3], rotation_deg: [3, -15, 0]}   # taught by showing; off the symmetry planes
  initial: {position_mm: [5, 9, -1], rotation_deg: [-4, 0, 12]}    # where servoing starts: a large error (Fig. 2b)

image:
  width_px: 256
  height_px: 256
  pixel_mm: 0.2               # x = (u - (width_px-1)/2) * pixel, y = v * pixel

ultrasound:                   # convolution-model simulator
  center_frequency_mhz: 7.5
  fractional_bandwidth: 0.6   # -6 dB bandwidth over centre frequency
  lateral_fwhm_mm: 0.5        # -6 dB width of the lateral PSF
  elevation_fwhm_mm: 1.0      # -6 dB slice thickness
  speed_of_sound_m_s: 1540
  attenuation_db_cm_mhz: 0.5  # one way
  tgc_compensation: 0.9       # fraction of the round-trip attenuation undone by the TGC
  dynamic_range_db: 50        # log compression range onto grey levels 0..255
  display_top_db: 18          # white: this many dB above the RMS echo of 0 dB tissue
  background_echogenicity_db: 0     # tissue around the object (<= -60 for anechoic water)
  object_echogenicity_db: -12       # hypoechoic object
  shadow_db: 0                # extra attenuation behind the object (0: no acoustic shadow)
  frame_noise_gray: 3         # per-frame acquisition noise, std in grey levels (0: off)

volume:
  source: synthetic           # synthetic | png_stack | mhd
  path: ""                    # mhd: the .mhd file; png_stack: a folder of equally sized PNG slices
  min_mm: [-35, 0, -25]       # synthetic volume extent, world frame
  max_mm: [35, 66, 25]
  voxel_mm: [0.15, 0.05, 0.3] # x lateral, y axial, z elevation: fine enough to resolve the PSF
  stack_pixel_mm: [0.2, 0.2]  # png_stack: column and row size (world x and y)
  stack_spacing_mm: 0.5       # png_stack: distance between slices (world z)
  stack_origin_mm: [0, 0, 0]  # png_stack: world position of pixel (0,0) of the first slice
  cache_dir: .usvs_cache      # synthetic volumes are cached here, keyed by their parameters
  max_memory_mb: 2048         # a volume larger than this is refused before allocation

servo:
  gain: 0.3                   # lambda [1/s]
  interaction: current        # L^ of v = -lambda L^+ (s - s*), vpServo's types: current L(s) (the paper's law) |
                              # desired L* (constant, learnt at probe.desired) | mean (L + L*)/2; not with model.kind online
  features: five              # five: s = (xg, yg, alpha, a, l1), the paper's (one motion left free) | six: and the skew
                              # invariant of the order-3 moments, for the sixth DOF (docs/sixth_feature.md)
  rate_hz: 25
  max_iterations: 2000
  max_linear_speed_mm_s: 10   # velocity limits of the probe holder: the screw is scaled down to them
  max_angular_speed_deg_s: 10
  latency_frames: 0           # frames between an image and its command reaching the robot
  max_held_frames: 5          # dropped frames (black or frozen) held with zero velocity before stopping
  plane_search:               # the learned plane along the motion five features leave free (docs/sixth_feature.md)
    method: none              # none: converged when the five features are | ncc: then sweep that motion, the five
                              # held, for the B-scan whose speckle correlates best with the taught one's,
                              # and go back there; plane_not_found when no peak reaches min_ncc. The sweep's law
                              # is on the five features and the current L, whatever servo.features and
                              # servo.interaction say for the approach (with six, the skew picks the family of planes)
    speed_mm_s: 0.5           # of the sweep, at the equivalent radius of the desired section
    range_mm: 20              # swept on each side of where the five features converged
    min_ncc: 0.3              # a peak of the speckle's correlation below this is not the taught plane (off it: < 0.05)
    ncc_drop: 0.1             # the correlation must fall by this on both sides of a peak
    tolerance_mm: 0.01        # of the return to the peak (the correlation's peak is about 0.3 mm wide)
    mirror_hops: 0            # after a sweep without a peak, go to the next mirror twin of where the five converged
                              # (the same section, mirrored in a plane of symmetry of the model) and search again;
                              # up to 3 (with a wrong model the way there can lose the object: docs/sixth_feature.md)
    secant_gain: 0            # beta in 0..1 of a secant (Broyden) correction of L along the sweep, from the five
                              # features' measured change: where the model's normals are not the object's, the
                              # features lag behind a sweep along the model's n (SecantUpdate.h); 0: none
    secant_frames: 10         # K: frames between the two ends of each secant
  convergence:                # converged: every feature error below its tolerance for hold_frames frames
    xg_mm: 0.1
    yg_mm: 0.1
    alpha_deg: 0.5
    area_percent: 1           # of the desired area a*
    l1_mm: 0.1
    skew: 0.0001              # of the sixth feature (servo.features: six), dimensionless; 0.0028 at probe.desired
    hold_frames: 10

contour:                      # polar Fourier active contour (paper eqs. 4-7) that segments each B-scan
  harmonics: 8                # h: rho(u) = q0 + sum_k q_k cos ku + q_(k+h) sin ku, k = 1..h
  samples: 64                 # N: contour samples of the Fourier projection of the image force (>= 4h)
  intensity: power            # region force acts on: power (log compression undone, unbiased edge) | envelope | log (grey levels)
  dynamic_range_db: 50        # log compression of the grey levels to undo (the scanner's; here ultrasound.dynamic_range_db)
                              # Lengths in mm, whatever the B-scan's pixel size (the former _px keys still
                              # load, converted with image.pixel_mm)
  smoothing_mm: 0.4           # sigma of the Gaussian smoothing of the intensity
  psf_sigma_mm: 0.11          # sigma of the image's own blur of the power, |PSF|^2 in-plane: the contour
                              # corrects the half-way level of its curved edge, blurred by sigma_b^2 = this^2 + smoothing_mm^2
  region_weight_mm: 0.6       # w: radial speed of the region force at full contrast [mm per step]
  length_weight: 1.0e-4       # alpha_s: length regularisation of E_int (eq. 5)
  curvature_weight: 1.0e-5    # beta_s: curvature regularisation of E_int (eq. 5)
  area_weight: 0              # lambda_a: area term (> 0 shrinks like a balloon; 0: the region force balances)
  step: 1.0                   # tau of the semi-implicit step (C/tau + K) q+ = (C/tau) q + Q(q)
  band_mm: 1.6                # width of the inside and outside bands of the region means and of the local edge probe
  mean_harmonics: 2           # L: the local means c_in, c_out vary along the contour as Fourier series of order L
                              # (absorbs the depth gradient that a partial TGC leaves; 0: constant means)
  capture_harmonics: 3        # cold start: the capture phase (global means, wide capture range) moves only these harmonics
  capture_mean_harmonics: 2   # cold start: the order of c_out's fit in the capture phase, at most mean_harmonics
  capture_tolerance_mm: 0.02  # cold start: the capture phase stops below this RMS motion
  capture_band_ratio: 0       # cold start: the capture phase's outside band is max(band_mm, this x the curve's
                              # mean radius) wide: 1 reads the wall beyond a seed circle well inside a large object
  tolerance_mm: 0.004         # converged when the RMS radial motion of one step is below this
  max_iterations: 300         # steps before giving up (status not_converged, exit 1)
  contrast: auto              # object vs surroundings: auto | dark (egg in tissue) | bright (heart in water)
  min_contrast_db: 3          # failure (low_contrast) below this inside/outside contrast [dB]
  min_edge_support: 0.7       # failure (weak_edge) when fewer contour samples see a local edge of the right sign
  min_radius_mm: 0.8          # failure (collapsed) below this mean radius
  init_smoothing_mm: 0.8      # sigma of the smoothing before the automatic Otsu initialisation
  edge_fit:                   # after each convergence, a least-squares fit of an erf edge to the unsmoothed
                              # intensity along 4N rays (PolarContour.h, eq. E): the precision the smoothing
                              # costs, and the egg's lateral bias (the speckle's pull towards the bright side)
    profile: erf              # erf: the profile of the intensity itself | rank: of the samples' ranks among the
                              # bright band's, which no monotone grey map changes (log, gamma: EdgeFit.h, eq. E_r)
    iterations: 3             # Gauss-Newton steps (0: no edge fit)
    sigma_mm: 0.14            # sigma_e of the erf edge profile (with rank: the scanner's blur of the edge)
    step_mm: 0.1              # spacing of the fit's samples along each ray, at least half a pixel (in mm, so
                              # that the fit's cost does not grow with the pixel density)
    noise_floor: 1.5          # weights 1/(|mu| + noise_floor * contrast)^2: the speckle's sd, floored
  teach_seed_px: []           # the seed at probe.desired, as a click on the desired B-scan gives it: [u, v]
                              # (radius estimated) or [u, v, r] [px]; [] for the automatic initial circle
  start: automatic            # the contour of the first frame after teaching starts from: automatic (the automatic
                              # initial circle) | seed (the circle of teach_seed_px, as a click at the same place)

faults:                       # faults injected into the acquisition, for robustness tests (all off here)
  drop_period: 0              # every Nth frame starts a drop (0: no drops)
  drop_burst: 1               # frames lost per drop
  drop_kind: black            # black (no signal) | frozen (the previous frame again)
  shadow_width_mm: 0          # a shadow band sweeping laterally across the image (0: none)
  shadow_db: 20               # attenuation inside the band
  shadow_speed_mm_s: 2        # its lateral speed, from the left edge of the image
