# Closed objects in real ultrasound DICOMs the project can ship itself: the files of the PyPI package
# pydicom-data 1.0.0 (MIT; data_store/data/ in site-packages, found through its DataStore API), for
# test_shipped_real_images.py. No pixel-exact truth ships with them, so each object has two
# ellipses placed by eye on the frame, as in ../shared/data/real/targets.yaml: a segmentation
# passes when its region holds >= 95 % of `inner` and >= 95 % of its own area lies inside `outer`.
#
# Coordinates are pixels of the DICOM frame as stored (u column, v row, 0-based, the top-left
# pixel's centre at 0, 0); ellipses are [u0, v0, a, b], axis-aligned; `seed` is the circle [u, v, r]
# a user's click gives (inside, near the centre), and its first two numbers the click as a point
# alone. `frame` is the 0-based frame of a multi-frame file (usvs segment --frame). The pixel size
# comes from each file's ultrasound region.
#
# `expected` says, for the seed as a circle and as a point, whether the criterion passes with the
# current contour (pass) or is a known miss (fail: the test then requires an honest failure, exit 1
# with a failure status, or reports a converged region that misses the bounds as an expected
# failure, and fails as soon as the object passes, so that it is moved to pass). Bounds are what the
# image shows; they are not moved to follow the contour. The comments give the result measured.
#
# color3d_jpeg_baseline.dcm: SonoSite cardiac cine, apical four-chamber view, 120 frames 33.3 ms
# apart (about four beats), 640 x 480, 0.510 mm pixels. The mitral valve is closed (a bright line
# across the left ventricle's base) in frames 24-33, 49-61, 75-87 and from about 105 to 116, open
# between: end-diastole is where the valve closes, end-systole where it opens.
# Objects: the left ventricle at end-diastole and end-systole of beats 1 and 3, and the left atrium
# at end-systole of beat 2, the only frame where the interatrial septum shows, faintly, down to the
# atrial floor. Left out: the right ventricle (its free wall is lost in the lateral dropout) and the
# right atrium (its lateral wall is missing at every phase), and the left atrium of the other beats
# (the septum drops out over its lower 40-50 px, so the atria join).
#
# Also looked at and left out, none holding a closed object:
#   gdcm-US-ALOKA-16.dcm: pelvis, two panels; the anechoic bladder is cut by the panel edges in both,
#     and the hypoechoic region below it has no boundary to place bounds on.
#   US1_UNCR.dcm (GE LOGIQ 700): a dual display (each setting twice: 630P630, 78F78, 44CG43) of a
#     lymph node with power Doppler filling it; in each half the node runs into the split at u = 318.
#   JPGLosslessP14SV1_1s_1f_8b.dcm: Philips adult echo with an ascending-aorta measurement; a
#     speckled field with an open vessel, no closed structure.
#   OBXXXX1A*.dcm: Philips OB frame of water or a phantom: an empty field under the probe.
#   color-pl.dcm, color-px.dcm: a 256 x 120 echo frame with colour flow filling the chambers.

lv_ed_24:
  file: color3d_jpeg_baseline.dcm
  frame: 24
  description: >-
    left ventricle at end-diastole (beat 1, the first frame with the mitral valve closed): lumen
    u 322-418, v 135-260 between the septum, the lateral wall, the apex and the closed leaflets;
    a bright trabeculation at (370, 160) inside
  seed: [368, 205, 28]
  inner: [368, 205, 34, 40]
  outer: [367, 198, 72, 86]
  # circle: passes, 100 % of inner covered, 100 % inside (264 steps); point: passes, 100 %, 100 %
  expected: {circle: pass, point: pass}

lv_es_32:
  file: color3d_jpeg_baseline.dcm
  frame: 32
  description: >-
    left ventricle at end-systole (beat 1, one frame before the last with the mitral valve closed,
    33): lumen u 323-400, v 150-250, its base the slanted line of the closed leaflets
  seed: [362, 203, 24]
  inner: [362, 203, 27, 33]
  outer: [363, 200, 58, 72]
  # circle: passes, 100 % of inner covered, 96.2 % inside (248 steps: the curve reaches further into the
  # apex than at mean_harmonics 2, 99.7 %); point: passes, 100 %, 96.2 %
  expected: {circle: pass, point: pass}

la_es_60:
  file: color3d_jpeg_baseline.dcm
  frame: 60
  description: >-
    left atrium at end-systole (beat 2, one frame before the last with the valve closed, 61), at
    its largest: lumen u 310-405, v 250-338 under the closed mitral leaflets; the interatrial
    septum on its left is a faint line from (315, 270) to (300, 315)
  seed: [360, 296, 25]
  inner: [360, 296, 32, 30]
  outer: [356, 294, 70, 62]
  # circle: passes, 100 % of inner covered, 99.3 % inside (217 steps); point: passes, 100 %, 99.3 %.
  # With the local means of order 2 (mean_harmonics 2) the curve leaked through the faint septum into
  # the right atrium (71 % inside)
  expected: {circle: pass, point: pass}

lv_ed_76:
  file: color3d_jpeg_baseline.dcm
  frame: 76
  description: >-
    left ventricle at end-diastole (beat 3, the mitral valve closed since frame 75): lumen
    u 308-412, v 140-270 above the closed leaflets; a bright trabeculation at (368, 168) inside
  seed: [360, 208, 28]
  inner: [360, 208, 36, 38]
  outer: [360, 205, 76, 90]
  # circle: passes, 100 % of inner covered, 100 % inside (457 steps); point: passes, 100 %, 100 %
  expected: {circle: pass, point: pass}

lv_es_86:
  file: color3d_jpeg_baseline.dcm
  frame: 86
  description: >-
    left ventricle at end-systole (beat 3, one frame before the last with the valve closed, 87):
    lumen u 318-393, v 145-250
  seed: [352, 200, 24]
  inner: [352, 200, 26, 35]
  outer: [352, 195, 58, 72]
  # circle: passes, 99.5 % of inner covered, 99.8 % inside (158 steps); point: passes, 99.6 %, 99.7 %
  expected: {circle: pass, point: pass}
