# Real B-mode images, whose scanner's log compression is unknown: the contour's region force acts
# on the grey levels (the log of the echo envelope, where speckle has the same spread in every
# tissue), not on the power that undoing an assumed dynamic range would give. For
# `usvs segment IMAGE --config config/segment/real_bmode.yaml --init U,V[,R]` on a scanner's PNG or DICOM;
# its lengths are in mm, so it serves any pixel size (a DICOM's ultrasound region gives it, a PNG
# takes --set image.pixel_mm=...). Keys not given here take the defaults documented in
# egg_simulation.yaml. For segmentation only (config/segment/: no scene to servo in).

model:
  kind: online

contour:
  intensity: log              # the grey levels: the log-compressed envelope as the scanner shows it
  max_iterations: 1500        # faint walls (a cine's chambers) move the curve slowly: 300 steps stop them not_converged
  mean_harmonics: 4           # the local means follow a faint wall along the converged curve (a chamber's septum);
                              # the capture keeps capture_mean_harmonics (2), so that a small circle in a chamber
                              # does not follow its trabeculations (docs/real_images.md)
  capture_band_ratio: 1       # a click's circle lies well inside a chamber: the capture reads the wall up to
                              # twice its radius away, not the band_mm beside it (docs/real_images.md)
  edge_fit:
    profile: rank             # the edge where the ranks say the powers mix half and half, whatever the
                              # scanner's grey map: the grey levels' own half-way level lies on the dark side
                              # (docs/real_images.md)
