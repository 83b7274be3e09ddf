# The paper's eleven shaders searched at the paper's budget with a choice of width model per
# replaced node (issue 13): dataflow, moments or gradient, picked by two more bits per candidate;
# Nelder-Mead fits a dataflow node's affine terms or the other models' scale (docs/moments.md).
# Compare with configs/paper.yaml, the same jobs with the default (dataflow widths,
# clbl.bandlimit.widths.DEFAULT_SEARCH).  Run with
#   clbl sweep configs/moments.yaml
name: moments
experiments:        # relative to this file, in the order of the paper's Table 2
  - paper/step.yaml
  - paper/ridges.yaml
  - paper/pulse.yaml
  - paper/noise1.yaml
  - paper/checker.yaml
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
