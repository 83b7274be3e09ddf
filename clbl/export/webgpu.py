"""WebGPU on the CPU: ``wgpu`` (wgpu-native, naga) on Mesa's lavapipe Vulkan driver, headless.

It validates WGSL (naga's front end, with its located messages), and runs compute shaders written
in WGSL or compiled to SPIR-V (HLSL through glslangValidator), so clbl can check that its WGSL and
HLSL exports compute what its OpenCL kernels compute, on the same per-pixel inputs.  Debian's
``mesa-vulkan-drivers`` provides lavapipe (``make test`` installs it); without a Vulkan adapter the
calls raise :class:`WebGPUError` naming the package.
"""

from __future__ import annotations

import functools
import os

import numpy as np

WORKGROUP = 64


class WebGPUError(RuntimeError):
    """No WebGPU adapter, or a shader that naga or the driver refused (the message says why)."""


@functools.lru_cache(maxsize=None)
def device():
    """The process's one wgpu device (lavapipe, or whatever adapter wgpu finds)."""
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")  # wgpu-native warns without one
    try:
        import wgpu
    except ImportError as exc:
        raise WebGPUError(f"the wgpu package is missing ({exc}): pip install wgpu") from None
    try:
        adapter = wgpu.gpu.request_adapter_sync(power_preference="low-power")
    except Exception as exc:  # wgpu raises its own error types
        adapter, why = None, str(exc)
    else:
        why = "none found"
    if adapter is None:
        raise WebGPUError(f"no WebGPU adapter ({why}); on Debian: apt-get install "
                          "mesa-vulkan-drivers (lavapipe)")
    features = [f for f in adapter.features if f == "spirv-shader-passthrough"]
    return wgpu, adapter, adapter.request_device_sync(required_features=features)


def adapter_name() -> str:
    _, adapter, _ = device()
    info = adapter.info
    return f"{info.get('device', '?')} ({info.get('adapter_type', '?')}, {info.get('backend_type', '?')})"


def shader_module(code: str | bytes, label: str = "clbl"):
    """A shader module from WGSL text or SPIR-V bytes; :class:`WebGPUError` with naga's message."""
    _, _, dev = device()
    try:
        return dev.create_shader_module(label=label, code=code)
    except Exception as exc:
        raise WebGPUError(f"{label}: {exc}") from None


def validate_wgsl(text: str, label: str = "shader.wgsl") -> None:
    """Raise :class:`WebGPUError` unless naga accepts ``text`` (every entry point included)."""
    shader_module(text, label)


def run_compute(module, entry: str, inputs: np.ndarray, n_out: int, count: int,
                params: tuple[int, ...] = ()) -> np.ndarray:
    """Dispatch ``entry`` on ``count`` invocations (workgroups of :data:`WORKGROUP`), binding 0 the
    float32 ``inputs``, binding 1 ``n_out`` float32 outputs, binding 2 (when ``params``) four
    uint32 uniforms; returns the outputs."""
    wgpu, _, dev = device()
    data = np.ascontiguousarray(inputs, np.float32).ravel()
    buf_in = dev.create_buffer_with_data(data=data if data.size else np.zeros(1, np.float32),
                                         usage=wgpu.BufferUsage.STORAGE)
    buf_out = dev.create_buffer(size=4 * max(n_out, 1),
                                usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    entries = [{"binding": 0, "resource": {"buffer": buf_in}},
               {"binding": 1, "resource": {"buffer": buf_out}}]
    if params:
        uni = np.zeros(4, np.uint32)
        uni[: len(params)] = params
        buf_par = dev.create_buffer_with_data(data=uni, usage=wgpu.BufferUsage.UNIFORM)
        entries.append({"binding": 2, "resource": {"buffer": buf_par}})
    try:
        pipeline = dev.create_compute_pipeline(layout="auto",
                                               compute={"module": module, "entry_point": entry})
        group = dev.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=entries)
    except Exception as exc:
        raise WebGPUError(f"{entry}: {exc}") from None
    groups = -(-count // WORKGROUP)
    if groups > 65535:
        raise WebGPUError(f"{count} invocations exceed one dispatch (65535 workgroups of "
                          f"{WORKGROUP}); split the call")
    enc = dev.create_command_encoder()
    cpass = enc.begin_compute_pass()
    cpass.set_pipeline(pipeline)
    cpass.set_bind_group(0, group)
    cpass.dispatch_workgroups(groups)
    cpass.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(buf_out), np.float32)[:n_out].copy()


def scene_points(view, sigma_px: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel centre of ``view``: the inputs at the harness's slots (n, SLOT_COUNT), from
    clbl's numpy scene with the analytic footprint as sigma, and the hit mask (n,)."""
    from clbl.scene import pixel_centers, scene_inputs
    from clbl.scene.camera import footprint
    from clbl.scene.inputs import INPUTS, SLOT_COUNT

    cam, w, h = view.camera, view.width, view.height
    x, y = pixel_centers(w, h)
    values = scene_inputs(cam, w, h, x, y)
    values["sigma"] = footprint(cam, w, h, x, y, sigma_px)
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
        from clbl.export.forms import compute_source
        from clbl.lang import types as T

        self.channels = T.size(root.ty)
        self.source = compute_source(root, target)
        if target == "wgsl":
            self.module = shader_module(self.source, "clbl_cs.wgsl")
        elif target == "hlsl":
            from clbl.export.validate import compile_hlsl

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
