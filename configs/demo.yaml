# make demo: the paper's example shaders with the quick search budget, so the
# whole sweep runs in minutes.  base is laid over each experiment file, so only
# the budget and the image size change from configs/paper/.
name: demo
experiments:        # relative to this file
  - paper/checker.yaml
  - paper/pulse.yaml
  - paper/ridges.yaml
  - paper/circles1.yaml
  - paper/perlin.yaml
base:
  search:
    preset: quick   # population 24, 6 generations, 2 restarts
  scene:
    size: 256
    motion:         # flicker along the camera paths, and an animated preview of each
      frames: 8
workers: 2
