# The paper's suite on a sphere instead of the plane (docs/geometry.md): each of Dorn et
# al. 2015's shaders with its own file's search budget (configs/paper/), every view's camera
# looking at a sphere that fills the frame (so only shading, not a silhouette, is compared).
# The texture is scaled by 10 (the plane's views: 4 or 3), so that the sphere's footprints,
# sigma about 0.01 to 0.09 texture units over the views (the plane's middle distance), reach
# where the suite's patterns alias towards the frame's edges.  Run with
#   clbl sweep configs/geometry.yaml
# and for the hyperboloid, add  grid: {scene.geometry: [sphere, hyperboloid]}.
name: geometry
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
    geometry: sphere
    texture_scale: 10
workers: 1          # one job at a time: its kernel-time ratios are then measured on an idle machine
