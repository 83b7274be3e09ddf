"""WebGPU on the CPU: ``wgpu`` (wgpu-native, naga) on Mesa's lavapipe Vulkan driver, headless.

It validates WGSL (naga's front end, with its located messages), and runs compute shaders written
in WGSL or compiled to SPIR-V (HLSL through glslangValidator), so clbl can check that its WGSL and
HLSL exports compute what its OpenCL kernels compute, on the same per-pixel inputs.  Debian's
``mesa-vulkan-drivers`` provides lavapipe (``make test`` installs it); without a Vulkan adapter the
calls raise :class:`WebGPUError` naming the package.  The device lives in a worker process
(clbl.export.webgpu_worker says why); calls here send it requests.
"""

from __future__ import annotations

import atexit
import functools
import pickle
import select
import subprocess
import sys
import tempfile

import numpy as np

from clbl.export.forms import compute_source
from clbl.export.glslang import compile_hlsl
from clbl.lang import types as T
from clbl.scene import pixel_centers, scene_inputs
from clbl.scene.camera import footprint, footprint_cross
from clbl.scene.inputs import INPUTS, SLOT_COUNT

#: seconds a call may wait for the worker's answer (a validation takes milliseconds, a compute
#: render of a view seconds); past it the worker is killed and the call fails
WORKER_TIMEOUT_S = 300


class WebGPUError(RuntimeError):
    """No WebGPU adapter, or a shader that naga or the driver refused (the message says why)."""


class _Worker:
    """clbl.export.webgpu_worker in a child process, started on first use, one per process."""

    def __init__(self):
        self.log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen([sys.executable, "-m", "clbl.export.webgpu_worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.log)
        atexit.register(self.close)

    def call(self, op: str, *args):
        stdin, stdout = self.proc.stdin, self.proc.stdout
        assert stdin is not None and stdout is not None  # both are pipes
        try:
            pickle.dump((op, args), stdin)
            stdin.flush()
            if not select.select([stdout], [], [], WORKER_TIMEOUT_S)[0]:
                self.proc.kill()
                _worker.cache_clear()  # (the next call starts another)
                raise WebGPUError(f"the WebGPU worker did not answer {op} within "
                                  f"{WORKER_TIMEOUT_S} s; it was stopped")
            ok, value = pickle.load(stdout)
        except (BrokenPipeError, EOFError):
            self.proc.wait(timeout=5)
            self.log.seek(0)
            tail = self.log.read().decode(errors="replace").strip().splitlines()[-5:]
            raise WebGPUError(f"the WebGPU worker process died (exit {self.proc.poll()}): "
                              + " | ".join(tail)) from None
        if not ok:
            raise WebGPUError(value)
        return value

    def close(self):
        if self.proc.poll() is None:
            assert self.proc.stdin is not None  # a pipe
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()


@functools.lru_cache(maxsize=None)
def _worker() -> _Worker:
    return _Worker()


def adapter_name() -> str:
    """The WebGPU adapter, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (CPU, Vulkan)"."""
    return _worker().call("adapter_name")


class ShaderModule:
    """WGSL text or SPIR-V bytes, checked by naga when made; compiled by the worker on use."""

    def __init__(self, code: str | bytes, label: str = "clbl"):
        self.code, self.label = code, label
        _worker().call("validate", code, label)


def shader_module(code: str | bytes, label: str = "clbl") -> ShaderModule:
    """A shader module from WGSL text or SPIR-V bytes; :class:`WebGPUError` with naga's message."""
    return ShaderModule(code, label)


def validate_wgsl(text: str, label: str = "shader.wgsl") -> None:
    """Raise :class:`WebGPUError` unless naga accepts ``text`` (every entry point included)."""
    shader_module(text, label)


def run_compute(module: ShaderModule, entry: str, inputs: np.ndarray, n_out: int, count: int,
                params: tuple[int, ...] = ()) -> np.ndarray:
    """Dispatch ``entry`` on ``count`` invocations (workgroups of 64), binding 0 the float32
    ``inputs``, binding 1 ``n_out`` float32 outputs, binding 2 (when ``params``) four uint32
    uniforms; returns the outputs.  The pipeline is compiled once per module and entry."""
    return _worker().call("run", module.code, module.label, entry,
                          np.ascontiguousarray(inputs, np.float32), n_out, count, tuple(params))


def scene_points(view, sigma_px: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel centre of ``view``: the inputs at the harness's slots (n, SLOT_COUNT), from
    clbl's numpy scene with the analytic footprint as sigma, and the hit mask (n,)."""

    cam, w, h = view.camera, view.width, view.height
    x, y = pixel_centers(w, h)
    values = scene_inputs(cam, w, h, x, y)
    values["sigma"] = footprint(cam, w, h, x, y, sigma_px)
    values["sigma_st"] = footprint_cross(cam, w, h, x, y, sigma_px)
    points = np.zeros((w * h, SLOT_COUNT), np.float32)
    for i in INPUTS:
        v = np.asarray(values[i.name], np.float32).reshape(w * h, -1)
        points[:, i.slot: i.slot + v.shape[1]] = v
    return points, values["hit"]


class ComputeRenderer:
    """``shade_bl`` of a band-limited shader as a WebGPU compute shader: WGSL as exported, or
    the HLSL export compiled to SPIR-V by glslangValidator; renders views like
    ``ShaderProgram.render_1spp`` (background 0 where the ray misses)."""

    def __init__(self, root, target: str):
        self.channels = T.size(root.ty)
        self.source = compute_source(root, target)
        if target == "wgsl":
            self.module = shader_module(self.source, "clbl_cs.wgsl")
        elif target == "hlsl":
            self.module = shader_module(compile_hlsl(self.source, "comp", "clbl_cs"), "clbl_cs.spv")
        else:
            raise ValueError(f"no WebGPU compute path for target {target!r}")

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """(n, SLOT_COUNT) inputs -> (n, channels)."""
        n = len(points)
        out = run_compute(self.module, "clbl_cs", points, n * self.channels, n)
        return out.reshape(n, self.channels)

    def render(self, views, sigma_px: float = 0.5) -> np.ndarray:
        images = []
        for view in views:
            points, hit = scene_points(view, sigma_px)
            img = np.where(hit[:, None], self.evaluate(points), 0.0)
            images.append(img.reshape(view.height, view.width, self.channels))
        return np.stack(images).astype(np.float32)
