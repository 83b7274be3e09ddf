"""Running shaders on the OpenCL device: program cache, 1-spp, n-spp and
input-driven evaluation, all through one generated program per shader.

The same lowering produces every kernel (the render harness only varies how
pixels and samples are laid over lanes), so 1 spp, 16 spp and the 2048-spp
ground truth compare the same code.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from clbl.codegen.opencl import DEFAULT_LANES, INPUT_LAYOUT, program_source, source_key
from clbl.device import Device, get_device
from clbl.ir import nodes as N
from clbl.lang import types as T
from clbl.scene import CAMERA_PARAMS_LEN, MODES, camera_params, host_offsets, inputs, sample_pattern
from clbl.scene.sampling import HOST_OFFSETS
from clbl.source.files import on_deep_stack

NIN = inputs.SLOT_COUNT  # floats per lane in the harness's input array
BUILD_OPTIONS = ["-cl-std=CL1.2"]
# One fixed work-group shape for every launch: PoCL recompiles per local size, and
# left to choose it picks 2-D groups when several views are launched together, whose
# private state for a large shader overflowed the worker thread's stack (segfault).
GROUP = 16


class KernelBuildError(RuntimeError):
    """The OpenCL compiler rejected generated code; the message shows the line."""


class DeviceMemoryError(RuntimeError):
    """A launch needs a buffer larger than the device allocates."""


@dataclass(frozen=True)
class RenderSettings:
    sigma_px: float = 0.5
    footprint: str = "diagonal"  # or "l1", the paper's convention
    # 1-spp and population renders: blend with the background by the plane's analytic
    # coverage of the pixel filter (scene.cl's clbl_coverage); for band-limited shaders
    coverage: bool = False


def _build_error(source: str, log: str) -> KernelBuildError:
    lines = source.splitlines()
    shown = []
    # Compilers differ: "file:L:C: error: msg" (clang) or "error: file:L:C: msg" (PoCL),
    # which may name where a macro was spelled: "error: file:L:C <Spelling=...>: msg".
    for entry in log.splitlines():
        m = re.search(r"\.cl:(\d+):(\d+)(?: <[^>]*>)?: (?:error: )?(.*)$", entry) or \
            re.search(r":(\d+):(\d+): (?:error: )?(.*)$", entry)
        if m is None or "error" not in entry or "warning:" in entry:
            continue
        line, col, msg = int(m.group(1)), int(m.group(2)), m.group(3)
        text = lines[line - 1] if 0 < line <= len(lines) else ""
        shown.append(f"generated source line {line}:{col}: {msg}\n{text}\n{' ' * (col - 1)}^")
    detail = "\n".join(shown[:5]) or log.strip()[-2000:]
    return KernelBuildError("OpenCL build of generated code failed:\n" + detail)


def wait(queue, events) -> None:
    """Wait for ``events`` in short sleeps: Ctrl-C (a KeyboardInterrupt, raised between them)
    then stops a long launch at once, where a wait inside OpenCL held it until the kernel
    ended (a 16,384-spp truth: nine minutes)."""
    queue.flush()
    for event in events:
        pause = 1e-4
        while event.command_execution_status > cl.command_execution_status.COMPLETE:
            time.sleep(pause)
            pause = min(pause * 2, 0.01)


@contextlib.contextmanager
def _compiler_quiet():
    """A kernel build without its chatter: PoCL's clang prints "NNN warnings generated." on
    the process's stderr and pyopencl warns with the build log (internal paths) for every
    build; a failed build's log is read from the program (_build_error)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cl.CompilerWarning)
        sys.stderr.flush()
        saved = os.dup(2)
        try:
            with tempfile.TemporaryFile() as sink:
                os.dup2(sink.fileno(), 2)
                yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


class ShaderProgram:
    """A built program for one elaborated shader, with its kernels created once."""

    _cache: dict[tuple, cl.Program] = {}

    def __init__(self, root: N.Expr, device: Device | None = None, lanes: int = DEFAULT_LANES,
                 params=None):
        self.root, self.lanes = root, lanes
        self.device = device or get_device()
        self.channels = T.size(root.ty)
        self.source = program_source(root, lanes)
        key = (id(self.device.context), source_key(self.source))
        program = self._cache.get(key)
        if program is None:
            program = cl.Program(self.device.context, self.source)
            try:
                with _compiler_quiet():  # (LLVM recurses along a chain of selects)
                    on_deep_stack(program.build, options=BUILD_OPTIONS)
            except cl.RuntimeError as exc:
                log = program.get_build_info(self.device.device, cl.program_build_info.LOG)
                raise _build_error(self.source, log or str(exc)) from None
            self._cache[key] = program
        self.program = program
        self.k_1spp = cl.Kernel(program, "clbl_render_1spp")
        self.k_ss = cl.Kernel(program, "clbl_render_ss")
        self.k_eval = cl.Kernel(program, "clbl_eval")
        self.k_pop = cl.Kernel(program, "clbl_render_population")
        self.set_params(params)

    def set_params(self, values) -> None:
        """Kernel parameters (fitted width coefficients); no recompilation."""
        values = np.zeros(0, np.float32) if values is None else np.asarray(values, np.float32)
        # at least one float: OpenCL buffers cannot be empty
        self._params = self._buffer(np.concatenate([values.ravel(), np.zeros(1, np.float32)]))

    # buffers -------------------------------------------------------------
    def _buffer(self, array: np.ndarray) -> cl.Buffer:
        flags = cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR
        return cl.Buffer(self.device.context, flags, hostbuf=np.ascontiguousarray(array))

    def _out(self, nbytes: int) -> cl.Buffer:
        # checked here: OpenCL's own answer is an INVALID_BUFFER_SIZE with no sizes in it
        limit = self.device.device.max_mem_alloc_size
        if nbytes > limit:
            raise DeviceMemoryError(
                f"a render needs a {nbytes / 2**30:.1f} GiB output buffer; the device "
                f"{self.device.description} allocates at most {limit / 2**30:.1f} GiB at once "
                "(render fewer or smaller views)")
        return cl.Buffer(self.device.context, cl.mem_flags.WRITE_ONLY, nbytes)

    def _pad(self, n: int) -> int:
        """Pixel counts padded so every launch's first dimension is a multiple of GROUP."""
        step = self.lanes * GROUP
        return -(-n // step) * step

    @staticmethod
    def _local(dims: int):
        return (GROUP,) + (1,) * (dims - 1)

    def _cams(self, views):
        w, h = views[0].width, views[0].height
        if any((v.width, v.height) != (w, h) for v in views):
            raise ValueError("all views of one render must have the same size")
        cams = np.concatenate([camera_params(v.camera, w, h) for v in views])
        assert cams.size == CAMERA_PARAMS_LEN * len(views)
        return w, h, self._buffer(cams)

    def _read(self, out, views, npad, w, h, events):
        host = np.empty(len(views) * self.channels * npad, np.float32)
        wait(self.device.queue, events)
        cl.enqueue_copy(self.device.queue, host, out, wait_for=events)
        planes = host.reshape(len(views), self.channels, npad)[:, :, : w * h]
        return planes.reshape(len(views), self.channels, h, w).transpose(0, 2, 3, 1).copy()

    # launches ------------------------------------------------------------
    def launch_1spp(self, views, settings=RenderSettings()):
        """Enqueue a 1-spp render; returns (event, reader) for timing or reading."""
        w, h, cams = self._cams(views)
        npad = self._pad(w * h)
        out = self._out(len(views) * self.channels * npad * 4)
        args = (cams, self._params, np.int32(w), np.int32(h), np.int32(npad),
                np.float32(settings.sigma_px), np.int32(settings.footprint == "l1"),
                np.int32(settings.coverage), out)

        def launch():
            return self.k_1spp(self.device.queue, (npad // self.lanes, len(views)),
                               self._local(2), *args)

        return launch, lambda ev: self._read(out, views, npad, w, h, [ev])

    def launch_ss(self, views, spp: int, seed: int, settings=RenderSettings(),
                  mode: str = "shift"):
        """Enqueue an ``spp``-sample Gaussian-filtered render (deterministic pattern; ``mode``
        is how each pixel's samples are drawn, clbl.scene.sampling.MODES)."""
        if mode not in MODES:
            raise ValueError(f"unknown sampling mode {mode!r}; known: {', '.join(MODES)}")
        w, h, cams = self._cams(views)
        npad = self._pad(w * h)
        pattern = sample_pattern(spp, seed)
        if mode in HOST_OFFSETS:
            pattern = host_offsets(pattern, settings.sigma_px)
        # the kernel reads a at [0, n) and b at [n, 2n)
        pat = self._buffer(np.concatenate([pattern[:, 0], pattern[:, 1]]).astype(np.float32))
        out = self._out(len(views) * self.channels * npad * 4)
        args = (cams, self._params, np.int32(w), np.int32(h), np.int32(npad),
                np.float32(settings.sigma_px), np.int32(settings.footprint == "l1"), pat,
                np.int32(spp), np.uint32(seed), np.int32(MODES[mode]), out)

        def launch():
            return self.k_ss(self.device.queue, (npad // self.lanes, len(views)),
                             self._local(2), *args)

        return launch, lambda ev: self._read(out, views, npad, w, h, [ev])

    def launch_population(self, views, params: np.ndarray, pixels: np.ndarray | None = None,
                          settings=RenderSettings()):
        """Enqueue 1-spp renders of P parameter vectors (rows of ``params``) at once, on
        the flat pixel indices ``pixels`` (default all); the reader returns (P, V, n, C)."""
        params = np.ascontiguousarray(params, np.float32)
        count, stride = params.shape
        w, h, cams = self._cams(views)
        pixels = np.arange(w * h, dtype=np.int32) if pixels is None else np.asarray(pixels,
                                                                                     np.int32)
        n = len(pixels)
        npad = self._pad(n)
        index = self._buffer(np.concatenate([pixels, np.zeros(npad - n, np.int32)]))
        buf = self._buffer(np.concatenate([params.ravel(), np.zeros(1, np.float32)]))
        out = self._out(count * len(views) * self.channels * npad * 4)
        args = (cams, buf, np.int32(stride), np.int32(w), index, np.int32(npad),
                np.float32(settings.sigma_px), np.int32(settings.footprint == "l1"),
                np.int32(settings.coverage), out)

        def launch():
            return self.k_pop(self.device.queue, (npad // self.lanes, len(views), count),
                              self._local(3), *args)

        def read(event):
            host = np.empty(count * len(views) * self.channels * npad, np.float32)
            wait(self.device.queue, [event])
            cl.enqueue_copy(self.device.queue, host, out, wait_for=[event])
            planes = host.reshape(count, len(views), self.channels, npad)[..., :n]
            return planes.transpose(0, 1, 3, 2)

        return launch, read

    def render_1spp(self, views, settings=RenderSettings()) -> np.ndarray:
        """Images (V, H, W, C) sampled once at each pixel centre."""
        launch, read = self.launch_1spp(views, settings)
        return read(launch())

    def render_ss(self, views, spp: int, seed: int, settings=RenderSettings(),
                  mode: str = "shift") -> np.ndarray:
        """Images (V, H, W, C) averaging ``spp`` Gaussian-distributed samples per pixel."""
        launch, read = self.launch_ss(views, spp, seed, settings, mode)
        return read(launch())

    def evaluate(self, inputs: dict[str, np.ndarray]) -> np.ndarray:
        """The shader on explicit per-pixel inputs; (n,) or (n, C) like the interpreter."""
        n = len(next(iter(inputs.values())))
        npad = self._pad(n)
        planes = np.zeros((NIN, npad), np.float32)
        for name, value in inputs.items():
            value = np.asarray(value, np.float32).reshape(n, -1)
            base = INPUT_LAYOUT[name]
            planes[base: base + value.shape[1], :n] = value.T
        out = self._out(self.channels * npad * 4)
        source = self._buffer(planes)  # held until the copy below: PoCL aborts on freed buffers
        ev = self.k_eval(self.device.queue, (npad // self.lanes,), self._local(1), source,
                         self._params, np.int32(npad), out)
        host = np.empty(self.channels * npad, np.float32)
        wait(self.device.queue, [ev])
        cl.enqueue_copy(self.device.queue, host, out, wait_for=[ev])
        result = host.reshape(self.channels, npad)[:, :n].T
        return result[:, 0] if self.channels == 1 else result.copy()
