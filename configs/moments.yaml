# The paper's eleven shaders searched at the paper's budget with the moments width model beside
# dataflow (issue 13): a second bit per candidate picks each replaced node's width model, and
# Nelder-Mead fits a dataflow node's affine terms or a moments node's scale (docs/moments.md).
# Compare with configs/paper.yaml, the same jobs with dataflow widths only.  Run with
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
    widths: [dataflow, moments]
workers: 1          # one job at a time: its kernel-time ratios are then measured on an idle machine
