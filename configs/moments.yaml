# The paper's shaders whose band-limited error composition limits (issue 13), searched at the
# paper's budget with the moments width model beside dataflow: every genome's width fit starts
# from the better of the two, and a fit may mix them per node (docs/moments.md).  Compare
# with configs/paper.yaml's jobs of the same shaders.  Run with
#   clbl sweep configs/moments.yaml
name: moments
experiments:        # relative to this file
  - paper/circles1.yaml
  - paper/wood.yaml
  - paper/noise2.yaml
  - paper/circles2.yaml
  - paper/perlin.yaml
base:
  search:
    widths: [dataflow, moments]
workers: 1          # one job at a time: its kernel-time ratios are then measured on an idle machine
