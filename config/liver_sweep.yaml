# Servoing on real tissue: a hepatic vessel in the volume reconstructed from the ImFusion liver
# sweep (140 tracked freehand B-scans of a volunteer's liver; ../shared/data/real, CC BY 4.0,
# ImFusion GmbH). No model: the normals behind L are estimated online. docs/liver.md says how
# the structure was chosen and what was measured. Keys not given here take the defaults
# documented in egg_simulation.yaml.
#
# The sweep is not shipped: write it as a PLUS sequence metafile first, then run from that
# folder (volume.path and volume.cache_dir are relative to the working directory) or give its
# path with --set volume.path=...:
#   python -m usvs_tools.imf_sweep PATH/TO/liver_sweep_imfusion --out liver_sweep.seq.mha
#   usvs run PATH/TO/config/liver_sweep.yaml --out run

volume:
  source: sequence            # reconstructed once (about 20 s), then read from volume.cache_dir
  path: liver_sweep.seq.mha
  sequence_spacing_mm: 0.5

# The desired plane is that of frame 40 of the sweep moved 6 mm along its normal, where the
# vessel is cut obliquely into a closed dark lens (about 25 x 8 mm) between two bright walls
# (at frame 40's own plane a branch joins it at some nearby poses). The virtual probe's face
# sits in that plane, about 19 mm above the vessel.
probe:
  desired: {position_mm: [-10.094, -20.109, 122.045], rotation_deg: [-8.762, 9.547, -13.925]}
  initial: {position_mm: [-10.408, -20.918, 120.217], rotation_deg: [-8.069, 8.64, -15.94]}   # start 4 of the test

image:                        # 57.6 x 48 mm around the vessel
  width_px: 192
  height_px: 160
  pixel_mm: 0.3

ultrasound:
  frame_noise_gray: 0         # the volume's own speckle; no simulated acquisition noise

model:
  kind: online

servo:
  gain: 0.2                   # 0.3 makes the area chatter at the walls (a limit cycle of ±5 %)
  max_iterations: 2000

contour:
  harmonics: 4
  intensity: log              # real grey levels (config/segment/real_bmode.yaml)
  max_iterations: 2000
  teach_seed_px: [97, 62, 9]  # a click inside the lens on the desired B-scan
  start: seed                 # the first frame starts from the seed too: the automatic circle misses the vessel
