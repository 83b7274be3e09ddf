"""The ranges a run is held to, whichever way it is asked for: the CLI's options (clbl.cli) and
the YAML keys (clbl.experiments.schema) read them here.  Past them a render would allocate
terabytes (a truth of 1e14 samples per pixel), overflow float32 (a pixel filter of 1e300
pixels) or start more processes than any machine runs."""

MAX_SPP_BASELINE = 65536
MIN_SPP_TRUTH, MAX_SPP_TRUTH = 16, 1 << 20
MIN_SIGMA_PX, MAX_SIGMA_PX = 0.01, 100.0  # pixels
MAX_WORKERS = 256
