"""Error metrics against a ground truth and device timing of kernels."""

from clbl.metrics import perceptual
from clbl.metrics.error import error_heatmap, psnr, rmse, rmse_per_view
from clbl.metrics.nonfinite import NonFinite, count_nonfinite
from clbl.metrics.timing import Timing, time_kernel, time_kernels

__all__ = ["NonFinite", "Timing", "count_nonfinite", "error_heatmap", "perceptual", "psnr", "rmse",
           "rmse_per_view", "time_kernel", "time_kernels"]
