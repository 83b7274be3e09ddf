"""A sweep's jobs: experiment files (or none) x a ``base`` laid over each x the product of a
``grid`` of dotted keys, as JSON-able dicts for :func:`experiment_from_dict`."""

from __future__ import annotations

import hashlib
import itertools
import re
from pathlib import Path
from typing import Any

from clbl.experiments.loading import _Source, experiment_from_dict
from clbl.experiments.schema import ExperimentConfig, SweepConfig


def _merge(under: dict, over: dict) -> dict:
    out = dict(under)
    for key, value in over.items():
        both = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = _merge(out[key], value) if both else value
    return out


def _text(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "+".join(_text(v) for v in value)
    return str(value).lower() if isinstance(value, bool) or value is None else str(value)


_UNSAFE = re.compile(r"[^A-Za-z0-9._+=-]+")


def _job_id(config: ExperimentConfig, keys: list[str], combo: tuple) -> str:
    shorts = [k.rsplit(".", 1)[-1] for k in keys]
    parts = [str(config.name)]
    for key, short, value in zip(keys, shorts, combo):
        if key == "name" or (key == "shader" and config.name == config.shader.stem):
            continue  # already in the name
        label = short if shorts.count(short) == 1 else key
        parts.append(f"{label}={Path(value).stem if key == 'shader' else _text(value)}")
    return "__".join(parts)


MAX_JOB_ID = 200  # (clbl.experiments.sweep holds job ids to this)


def _safe_id(text: str) -> str:
    """``text`` as a job id: other characters as '-', none of ``._+=-`` leading, and past
    MAX_JOB_ID characters its start and a digest of the whole (distinct ids stay distinct)."""
    safe = _UNSAFE.sub("-", text).lstrip("._+=-") or "job"
    if len(safe) <= MAX_JOB_ID:
        return safe
    digest = hashlib.blake2b(text.encode(), digest_size=8).hexdigest()
    return f"{safe[:MAX_JOB_ID - 18]}--{digest}"


def expand(sweep: SweepConfig) -> list[tuple[str, dict]]:
    """The sweep's jobs, as (job_id, JSON-able experiment dict) in a fixed order:
    experiment files in order, then the grid's product with keys sorted (shader first)."""
    sources = []
    for path in sweep.experiments:
        src = _Source.read(path)
        config = src.validate(ExperimentConfig, {"base_dir": Path(path).parent})
        sources.append({**src.data, "shader": str(config.shader)})
    keys = sorted(sweep.grid, key=lambda k: (k != "shader", k))
    jobs, seen = [], set()
    for source in sources or [{}]:
        for combo in itertools.product(*(sweep.grid[k] for k in keys)):
            data = _merge(source, sweep.base)
            for key, value in zip(keys, combo):
                for part in reversed(key.split(".")):
                    value = {part: value}
                data = _merge(data, value)
            config = experiment_from_dict(data)
            job_id, n = _safe_id(_job_id(config, keys, combo)), 1
            while job_id in seen:  # two files naming one shader, say
                n += 1
                job_id = _safe_id(f"{_job_id(config, keys, combo)}__{n}")
            seen.add(job_id)
            jobs.append((job_id, config.model_dump(mode="json")))
    return jobs
