# The paper's experiments: Dorn et al. 2015's shaders, each with the paper's
# search budget (set in its own file under configs/paper/).  Run with
#   clbl sweep configs/paper.yaml
# The rest of the paper's 11 shaders join this list as they are written.
name: paper
experiments:        # relative to this file
  - paper/step.yaml
  - paper/checker.yaml
  - paper/pulse.yaml
  - paper/ridges.yaml
  - paper/circles1.yaml
  - paper/circles2.yaml
workers: 1          # one job at a time: its kernel-time ratios are then measured on an idle machine
