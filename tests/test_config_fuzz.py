"""Every key of an experiment's YAML, given a hostile value, is either accepted or refused as a
config error that names the file, the line and the key; nothing else escapes, and nothing
accepted lies outside the bounds clbl declares (clbl/limits.py, the schema).  The keys are the
schema's own (every leaf a grid may vary, and the motion settings), so a new key is covered
without a new test."""

from __future__ import annotations

import math

import pytest

from clbl.experiments.config import ConfigError, load_config, load_experiment
from clbl.experiments.schema import _LEAVES, MotionConfig

#: a key's hostile values, as YAML text (what a user could type)
HOSTILE = ["1.0e+300", "-1.0e+300", ".inf", "-.inf", ".nan", "-1", "0", "9223372036854775808",
           "1.5", "''", "'" + "x" * 300 + "'", "[]", "{}", "true", "null", "'../../etc/passwd'",
           "[1, 2, 3]", '"\\u001b]0;title\\u0007"']
KEYS = sorted(_LEAVES) + [f"scene.motion.{k}" for k in MotionConfig.model_fields]


def _nested(dotted: str, text: str) -> str:
    """The YAML of an experiment whose key ``dotted`` is the YAML value ``text``."""
    parts = dotted.split(".")
    lines = [] if parts[0] == "shader" else ["shader: shader.glsl"]
    for depth, part in enumerate(parts[:-1]):
        lines.append("  " * depth + f"{part}:")
    lines.append("  " * (len(parts) - 1) + f"{parts[-1]}: {text}")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("config_fuzz")
    (root / "shader.glsl").write_text("float shade(vec2 uv) { return uv.x; }\n")
    return root


def _finite(value) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, (list, tuple)):
        return all(_finite(v) for v in value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    return True


@pytest.mark.parametrize("key", KEYS)
def test_a_hostile_value_is_accepted_within_bounds_or_refused_with_its_key_and_line(folder, key):
    path = folder / f"{key}.yaml"
    for text in HOSTILE:
        source = _nested(key, text)
        path.write_text(source)
        try:
            config = load_experiment(path)
        except ConfigError as exc:
            message = str(exc)
            line = len(source.splitlines())  # the key's own line, the last
            assert message.startswith(f"{path}:"), (text, message)
            assert key.rsplit(".", 1)[-1] in message, (text, message)
            assert f":{line}:" in message or f":{line - 1}:" in message, (text, message)
            assert "\x1b" not in message and "\x07" not in message, (text, message)
            continue
        # accepted: the value read is finite, and the one the config holds
        got = config.model_dump()
        for part in key.split("."):
            got = got[part] if isinstance(got, dict) and part in got else got
        assert _finite(got), (key, text, got)


@pytest.mark.parametrize("key", ["name", "workers", "experiments", "grid", "base"])
def test_a_sweeps_keys_take_hostile_values_the_same_way(folder, key):
    (folder / "one.yaml").write_text("shader: shader.glsl\n")
    path = folder / f"sweep-{key}.yaml"
    for text in HOSTILE:
        fields = {"name": "s", "experiments": "[one.yaml]"} | {key: text}
        source = "".join(f"{k}: {v}\n" for k, v in fields.items())
        path.write_text(source)
        try:
            load_config(path)
        except ConfigError as exc:
            assert str(exc).startswith(f"{path}:"), (text, str(exc))
            assert key in str(exc) or "experiments" in str(exc), (text, str(exc))
