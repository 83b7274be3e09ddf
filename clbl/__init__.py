"""clbl: automatic band-limiting of procedural shaders, evaluated in batch on OpenCL (PoCL)."""

__version__ = "0.1.0"
