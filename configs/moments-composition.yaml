# The shaders whose band-limited error composition limits (issue 13), searched at the paper's
# budget with a choice of width model per replaced node (dataflow, moments, gradient).  A
# shorter companion of configs/moments.yaml (all 11).  Run with
#   clbl sweep configs/moments-composition.yaml
name: moments-composition
experiments:        # relative to this file
  - paper/circles1.yaml
  - paper/wood.yaml
  - paper/brick.yaml
  - paper/noise2.yaml
  - paper/circles2.yaml
  - paper/perlin.yaml
base:
  search:
    widths: [dataflow, moments, gradient]
workers: 1          # one job at a time: its kernel-time ratios are then measured on an idle machine
