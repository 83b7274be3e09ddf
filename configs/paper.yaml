# The paper's experiments: Dorn et al. 2015's shaders, each with the paper's
# search budget (set in its own file under configs/paper/).  Run with
#   clbl sweep configs/paper.yaml
name: paper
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
  scene:
    motion: {}      # also render the final shader along the dolly, rotate and pan paths
                    # (12 frames at 128x128, 1024-spp truth) for flicker (docs/evaluation.md)
workers: 1          # one job at a time: its kernel-time ratios are then measured on an idle machine
