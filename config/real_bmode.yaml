# Real B-mode images, whose scanner's log compression is unknown: the contour's region force acts
# on the grey levels (the log of the echo envelope, where speckle has the same spread in every
# tissue), not on the power that undoing an assumed dynamic range would give. For
# `usvs segment IMAGE --config config/real_bmode.yaml --init U,V[,R]` on a scanner's PNG or DICOM;
# its lengths are in mm, so it serves any pixel size (a DICOM's ultrasound region gives it, a PNG
# takes --set image.pixel_mm=...). Keys not given here take the defaults documented in
# egg_simulation.yaml; `usvs run` on it servoes the default egg scene with online normals.

model:
  kind: online

probe:                        # the default egg scene's poses, for `usvs run`
  desired: {position_mm: [0, 12, 3], rotation_deg: [3, -15, 0]}
  initial: {position_mm: [5, 9, -1], rotation_deg: [-4, 0, 12]}

contour:
  intensity: log              # the grey levels: the log-compressed envelope as the scanner shows it
