"""OpenCL platform/device selection and the shared context + profiling queue.

clbl pins the system PoCL (Debian's ``pocl-opencl-icd``) by default.  The PyPI
wheel ``pocl-binary-distribution`` registers a second platform with the same
name but an older PoCL/LLVM that aborts the process on some AVX-512 CPUs, so
the platform is chosen by its *version string*, never by name alone.

A different device can be chosen with ``CLBL_DEVICE`` (or the CLI option
``--device``): ``"PLATFORM_SUBSTRING[:DEVICE_INDEX]"``, matched
case-insensitively against platform name, vendor and version, e.g.
``CLBL_DEVICE=nvidia`` or ``CLBL_DEVICE=pocl:0``.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass

import pyopencl as cl

from clbl.interrupt import reclaim_sigint


class DeviceError(RuntimeError):
    """No usable OpenCL device matches the request."""


@dataclass(frozen=True)
class Device:
    """A context with an in-order profiling queue on one device."""

    context: cl.Context
    queue: cl.CommandQueue

    @property
    def device(self) -> cl.Device:
        return self.context.devices[0]

    @property
    def description(self) -> str:
        d = self.device
        return f"{d.name.strip()} ({d.platform.version.strip()})"


def _pocl_rank(platform: cl.Platform) -> tuple:
    """Sort key preferring the newest system PoCL (>= 3.1, not the PyPI 3.0 wheel)."""
    version = platform.version
    is_pocl = "pocl" in version.lower()
    distro = "DISTRO" in version or "debian" in version.lower()
    try:
        number = tuple(int(p) for p in version.split("PoCL")[1].split()[0].split("+")[0].split(".")[:2])
    except (IndexError, ValueError):
        number = (0, 0)
    return (is_pocl, distro, number)


def _platforms() -> list[cl.Platform]:
    try:
        return cl.get_platforms()
    except cl.Error as exc:  # no ICD loader / no vendors
        raise DeviceError(
            "no OpenCL platform found; install PoCL with: apt-get install pocl-opencl-icd"
        ) from exc


def parse_spec(spec: str) -> tuple[str, int]:
    """``"PLATFORM_SUBSTRING[:DEVICE_INDEX]"`` → (lower-cased substring, index); checks the
    form only, so a command can refuse a malformed spec before opening OpenCL."""
    text, colon, index = spec.partition(":")
    if colon and not index.strip().isdigit():
        raise DeviceError(f"device spec {spec!r}: the part after ':' must be a device index "
                          "(0, 1, ...), e.g. 'pocl:0'")
    return text.lower(), int(index) if colon else 0


def select_device(spec: str | None = None) -> cl.Device:
    """Resolve a device spec (or ``CLBL_DEVICE``, or the system PoCL) to a device."""
    spec = spec if spec is not None else os.environ.get("CLBL_DEVICE")
    platforms = _platforms()
    if not spec:
        ranked = sorted((p for p in platforms if "pocl" in p.version.lower()), key=_pocl_rank)
        if not ranked:
            names = ", ".join(p.name for p in platforms) or "none"
            raise DeviceError(
                f"PoCL is not installed (platforms: {names}); run: apt-get install pocl-opencl-icd"
                " or choose a device with CLBL_DEVICE"
            )
        return ranked[-1].get_devices()[0]
    text, i = parse_spec(spec)
    matches = [
        p for p in platforms
        if text in f"{p.name} {p.vendor} {p.version}".lower()
    ]
    if not matches:
        known = "; ".join(f"{p.name} [{p.version}]" for p in platforms)
        raise DeviceError(f"no OpenCL platform matches {spec!r}; available: {known}")
    devices = sorted(matches, key=_pocl_rank)[-1].get_devices()
    if not 0 <= i < len(devices):
        raise DeviceError(f"device index {i} out of range for {spec!r} ({len(devices)} devices)")
    return devices[i]


def get_device(spec: str | None = None) -> Device:
    """The process-wide context and profiling queue for ``spec`` (or ``CLBL_DEVICE``)."""
    return _device_for(spec if spec is not None else os.environ.get("CLBL_DEVICE") or "")


@functools.lru_cache(maxsize=None)
def _device_for(spec: str) -> Device:
    device = select_device(spec)
    context = cl.Context([device])
    queue = cl.CommandQueue(context, properties=cl.command_queue_properties.PROFILING_ENABLE)
    reclaim_sigint()  # (PoCL's LLVM took SIGINT over)
    return Device(context, queue)
