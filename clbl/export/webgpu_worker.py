"""The process that owns clbl's wgpu device (clbl.export.webgpu starts it).

WebGPU runs in a process of its own: Mesa's lavapipe, PoCL and llvmpipe all drive LLVM, and in
one process a lavapipe pipeline compile was seen to take 190 s after OpenCL and OpenGL renders
(5 s alone).  Requests and replies are pickled over stdin and stdout:
``(op, args)`` → ``(True, value)`` or ``(False, message)``.
"""

from __future__ import annotations

import os
import pickle
import sys

import numpy as np

WORKGROUP = 64


class _Device:
    def __init__(self):
        os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")  # wgpu-native warns without one
        try:
            import wgpu
            from wgpu.backends.wgpu_native.extras import set_instance_extras
        except ImportError as exc:
            raise RuntimeError(f"the wgpu package is missing ({exc}): pip install wgpu") from None
        set_instance_extras(backends=["Vulkan"])
        try:
            adapter = wgpu.gpu.request_adapter_sync(power_preference="low-power")
        except Exception as exc:  # wgpu raises its own error types
            adapter, why = None, str(exc)
        else:
            why = "none found"
        if adapter is None:
            raise RuntimeError(f"no WebGPU adapter ({why}); on Debian: apt-get install "
                               "mesa-vulkan-drivers (lavapipe)")
        self.wgpu, self.adapter = wgpu, adapter
        self.dev = adapter.request_device_sync()
        self.modules: dict = {}
        self.pipelines: dict = {}

    def adapter_name(self) -> str:
        info = self.adapter.info
        return (f"{info.get('device', '?')} ({info.get('adapter_type', '?')}, "
                f"{info.get('backend_type', '?')})")

    def module(self, code, label):
        key = (code, label)
        if key not in self.modules:
            try:
                self.modules[key] = self.dev.create_shader_module(label=label, code=code)
            except Exception as exc:
                raise RuntimeError(f"{label}: {exc}") from None
        return self.modules[key]

    def validate(self, code, label):
        self.module(code, label)
        return None

    def run(self, code, label, entry, inputs, n_out, count, params):
        wgpu, dev = self.wgpu, self.dev
        key = (code, label, entry)
        if key not in self.pipelines:
            try:
                self.pipelines[key] = dev.create_compute_pipeline(
                    layout="auto", compute={"module": self.module(code, label), "entry_point": entry})
            except Exception as exc:
                raise RuntimeError(f"{entry}: {exc}") from None
        pipeline = self.pipelines[key]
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
            group = dev.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=entries)
        except Exception as exc:
            raise RuntimeError(f"{entry}: {exc}") from None
        groups = -(-count // WORKGROUP)
        if groups > 65535:
            raise RuntimeError(f"{count} invocations exceed one dispatch (65535 workgroups of "
                               f"{WORKGROUP}); split the call")
        enc = dev.create_command_encoder()
        cpass = enc.begin_compute_pass()
        cpass.set_pipeline(pipeline)
        cpass.set_bind_group(0, group)
        cpass.dispatch_workgroups(groups)
        cpass.end()
        dev.queue.submit([enc.finish()])
        return np.frombuffer(dev.queue.read_buffer(buf_out), np.float32)[:n_out].copy()


def main() -> int:
    inp, out = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # stray prints must not corrupt the replies
    device = None
    while True:
        try:
            op, args = pickle.load(inp)
        except EOFError:
            return 0
        try:
            if device is None:
                device = _Device()
            reply = (True, getattr(device, op)(*args))
        except Exception as exc:  # the parent raises it as WebGPUError
            reply = (False, str(exc))
        pickle.dump(reply, out)
        out.flush()


if __name__ == "__main__":
    sys.exit(main())
