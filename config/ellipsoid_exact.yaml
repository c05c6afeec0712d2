# The reference case: an ellipsoidal hypoechoic object and an exact model of it, so the
# interaction matrix is exact up to segmentation; lambda = 0.3 at 25 Hz. Keys not given
# here take the defaults documented in egg_simulation.yaml.

object:
  shape: ellipsoid
  center_mm: [0, 40, 0]
  semi_axes_mm: [20, 12, 10]
  rotation_deg: [0, 0, 0]

model:                        # exact: the same ellipsoid
  kind: ellipsoid
  center_mm: [0, 40, 0]
  semi_axes_mm: [20, 12, 10]
  rotation_deg: [0, 0, 0]

probe:
  desired: {position_mm: [0, 12, 3], rotation_deg: [3, -15, 0]}
  initial: {position_mm: [5, 9, -1], rotation_deg: [-4, 0, 12]}

servo:
  gain: 0.3
  rate_hz: 25
  max_iterations: 2000
