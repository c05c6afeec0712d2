# The ex-vivo experiment's analogue (MICCAI 2008, Fig. 3): a lobed, heart-like object of
# speckled tissue suspended in an anechoic water tank, an ellipsoid model fitted to it
# roughly (it is clearly not an ellipsoid), lambda = 0.07 at 25 Hz, an initial error
# like Fig. 3a. Keys not given here take the defaults documented in egg_simulation.yaml.
# Its three lobes make many sections nearly isotropic (μ20 ≈ μ02, μ11 ≈ 0), where α is
# ill-defined and cond(L) in SI passes 1e6; the loop hands vpServo L's rows in metres so
# that the area's direction is not cut by the pseudo-inverse there (docs/servo.md).

seed: 2

object:
  shape: lobed
  center_mm: [0, 38, 0]
  semi_axes_mm: [15, 12, 11]
  rotation_deg: [0, 0, 20]
  lobes: 3
  lobe_amplitude: 0.25

model:                        # the ellipsoid that best fits the lobed object, roughly
  kind: ellipsoid
  center_mm: [0.5, 38.5, 0]
  semi_axes_mm: [15.5, 12.5, 11]
  rotation_deg: [0, 0, 15]

probe:                        # desired: cond(L*) 4.4e3, off the model's symmetry planes
  desired: {position_mm: [0, 12, 4], rotation_deg: [8, -15, 10]}
  initial: {position_mm: [-3, 12, 2], rotation_deg: [8, -22, 2]}

ultrasound:
  background_echogenicity_db: -70   # water: no scatterers worth the name, black after log compression
  object_echogenicity_db: 0         # the heart's tissue

servo:
  gain: 0.07
  rate_hz: 25
  max_iterations: 4000

contour:
  harmonics: 6                # 2x the lobes: the section needs k = 1..6 and each harmonic more only adds speckle
                              # to the shape; 5 loses it (docs/accuracy.md)
  edge_fit:
    iterations: 0             # off: the slice thickness widens the edges of these oblique lobes unevenly (a dim
                              # halo outside), which the fit's erf does not match (docs/accuracy.md)
