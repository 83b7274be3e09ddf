# perlin: see the header comment of shaders/perlin.glsl.
# One of Dorn et al. 2015's shaders, searched with the paper's budget; every key
# not given here takes clbl's default (scene size 256, the paper and heldout
# view sets, sigma_px 0.5, 2048 spp ground truth).
shader: ../../shaders/perlin.glsl  # relative to this file
search:
  preset: paper   # population 200, 20 generations, 10 restarts (clbl.ga.presets)
  kernel: tent    # gauss, box or tent (clbl.bandlimit.primitives.KERNELS)
  seed: 0
