"""JSON as clbl writes it (metrics.json, a sweep's files): strict JSON, which has no
Infinity or NaN: a value that is not finite (the PSNR of an exact match) is written as null."""

from __future__ import annotations

import json
import math
from typing import Any


def finite(data: Any) -> Any:
    """``data`` with every float that is not finite as None, in dicts, lists and tuples."""
    if isinstance(data, float) and not math.isfinite(data):
        return None
    if isinstance(data, dict):
        return {k: finite(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [finite(v) for v in data]
    return data


def dumps(data: Any, **options) -> str:
    """``json.dumps`` of :func:`finite` ``data``, refusing anything else not JSON."""
    return json.dumps(finite(data), allow_nan=False, **options)
