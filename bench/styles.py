"""Shaders in other authors' styles at the default search: is each band-limited result at or
below 16 spp, at or below the supersampler of its own cost, and faithful?

    python bench/styles.py [--size 256] [--preset quick] [--widths W] [--only a,b] [--out DIR]

Runs ``clbl search`` (the defaults a user meets: quick preset, seed 0, tent kernel) on each
pattern shader of the convention corpus (tests/conventions: Shadertoy, GLSL, three.js, Godot
and library-function styles, each written for clbl in an author's manner, none copied), with
the options its ``// clbl:`` line gives.  Per shader it records the RMSE ratio of bl to 16 spp
on the training and held-out views, bl's cost in one-sample shades and its RMSE ratio to the
supersampler of that cost, and the contrast-loss flags; it writes a strip of the first training
view (truth | 1 spp | 16 spp | bl | bl's equal-cost supersampler) per shader, a Markdown table
and JSON (``DIR/styles.json``, default out/bench/styles, or out/bench/suite with --suite).
Ratios come from one run each; the times behind the equal-cost column are kernel times, and
they shift if the machine is busy.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "conventions"
#: the corpus's pattern shaders (the rest are convention checks: entry points, includes)
SHADERS = ("threejs/tinted_checker.frag", "function/blender_checker.glsl",
           "shadertoy/graph_paper.glsl", "shadertoy/truchet_arcs.glsl",
           "shadertoy/hex_cells.glsl", "shadertoy/voronoi_cells.glsl",
           "function/webgl_vnoise.glsl", "shadertoy/fbm_clouds.glsl",
           "shadertoy/sdf_shapes.glsl", "function/blender_bricks_fac.glsl",
           "shadertoy/rotating_stripes.glsl", "threejs/wave_stripes.frag",
           "threejs/sine_plasma.frag", "glsl/bos_tiled_discs.frag",
           "godot/floor_tiles_spatial.gdshader", "godot/warped_rings.gdshader",
           "function/simplex_snoise.glsl", "shadertoy/gradient_fbm_ramp.glsl")


def options(path: Path) -> list[str]:
    """The ``// clbl: ...`` line's options of a corpus file."""
    for line in path.read_text().splitlines()[:5]:
        if line.strip().startswith("// clbl:"):
            return shlex.split(line.split(":", 1)[1])
    return []


def _display(path: Path) -> np.ndarray:
    """An image written by clbl as RGB in [0, 1] (NaN as white, grey as RGB)."""
    from clbl.io import read_image

    image = np.clip(np.nan_to_num(read_image(path), nan=1.0), 0, 1)
    return (np.repeat(image, 3, axis=-1) if image.shape[-1] == 1 else image)[..., :3]


def strip(out: Path, spp: int | None) -> Path | None:
    """truth | 1spp | 16spp | bl | bl's equal-cost supersampler of the first training view."""
    from clbl.io import write_image

    views = sorted((out / "training").glob("*"))
    if not views:
        return None
    names = ["truth", "1spp", "16spp", "bl"] + ([f"{spp}spp"] if spp and spp != 16 else [])
    tiles = []
    for name in names:
        path = views[0] / f"{name}.exr"
        if path.exists():
            tiles.append(np.pad(_display(path), ((0, 0), (0, 4), (0, 0)), constant_values=1.0))
    target = out / "strip.png"
    write_image(target, np.concatenate(tiles, axis=1).astype(np.float32))
    return target


def experiment(path: Path, size: int, preset: str, widths: str | None, geometry: str) -> dict:
    """``clbl run``'s experiment for ``path`` with its ``// clbl:`` options and camera paths
    (8 frames at 128², for flicker): what ``clbl search`` runs, plus the motion."""
    entry, source, args = None, {}, options(path)
    for flag, value in zip(args[::2], args[1::2]):
        if flag == "--entry":
            entry = value
        elif flag == "--output":
            source["output"] = value
        elif flag == "--uniform":
            name, values = value.split("=", 1)
            source.setdefault("uniforms", {})[name] = [float(v) for v in values.split(",")]
        elif flag == "-I":
            source.setdefault("include", []).append(str((path.parent / value).resolve()))
        else:
            raise ValueError(f"{path}: no experiment key for {flag}")
    config = {"shader": str(path), "source": source,
              "scene": {"size": size, "geometry": geometry, "motion": {"frames": 8, "size": 128}},
              "search": {"preset": preset, "seed": 0, "kernel": "tent"},
              "output": {"images": True, "export_glsl": False, "report": False}}
    if entry:
        config["entry"] = entry
    if widths:
        config["search"]["widths"] = widths.split(",")
    return config


def run(path: Path, out: Path, size: int, preset: str, widths: str | None = None,
        geometry: str = "plane", motion: bool = False) -> dict:
    cmd = [sys.executable, "-m", "clbl.cli", "search", str(path), "--size", str(size),
           "--preset", preset, "--geometry", geometry, "-o", str(out), *options(path)]
    if widths:
        cmd += ["--widths", widths]
    if motion:  # the same search by clbl run, with camera paths (JSON is YAML)
        out.mkdir(parents=True, exist_ok=True)
        config = out.parent / f"{path.stem}.json"
        config.write_text(json.dumps(experiment(path, size, preset, widths, geometry)))
        cmd = [sys.executable, "-m", "clbl.cli", "run", str(config), "-o", str(out)]
    started = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - started
    if proc.returncode != 0:
        return {"shader": path.stem, "error": proc.stderr.strip().splitlines()[-1:], "wall_s": wall}
    m = json.loads((out / "metrics.json").read_text())
    same = m.get("equal_cost", {}).get("bl", {})
    held = m.get("equal_cost_heldout", {}).get("bl", {})
    return {"shader": path.stem, "style": path.parent.name, "wall_s": wall,
            "rmse_1spp": m["rmse"]["1spp"], "rmse_16spp": m["rmse"]["16spp"],
            "rmse_bl": m["rmse"]["bl"],
            "ratio": m["rmse"]["bl"] / m["rmse"]["16spp"],
            "ratio_heldout": m["rmse_heldout"]["bl"] / m["rmse_heldout"]["16spp"],
            "cost": same.get("cost"), "equal_cost_spp": same.get("spp"),
            "ratio_equal_cost": same.get("rmse_ratio"),
            "ratio_equal_cost_heldout": held.get("rmse_ratio"),
            "flip_ratio_16spp": m["flip"]["bl"] / m["flip"]["16spp"],
            "contrast_loss": [where for where, key in (("training", "contrast_loss"),
                                                        ("held-out", "contrast_loss_heldout"))
                              if m.get(key, {}).get("bl")],
            "local_samples": m.get("local_samples"), "fallback_rule": m.get("fallback_rule"),
            "fade_scale": m.get("fade_scale"),
            "chosen": m.get("chosen"),
            # the mean over camera paths of each method's flicker (--motion)
            "flicker_bl": m.get("flicker", {}).get("bl"),
            "flicker_16spp": m.get("flicker", {}).get("16spp"),
            "flicker_1spp": m.get("flicker", {}).get("1spp"),
            "strip": str(strip(out, same.get("spp")))}


def contact_sheet(rows: list[dict], out: Path, target: Path) -> Path:
    """One picture of every shader: a row each of truth | 1 spp | 16 spp | bl of its first
    training view, halved (2×2 pixel means), labelled."""
    from PIL import Image, ImageDraw

    names = ("truth", "1spp", "16spp", "bl")
    strips = []
    for r in rows:
        views = sorted((out / r["shader"] / "training").glob("*"))
        if "error" in r or not views:
            continue
        tiles = []
        for name in names:
            image = _display(views[0] / f"{name}.exr")
            h, w = image.shape[0] // 2 * 2, image.shape[1] // 2 * 2
            half = image[:h, :w].reshape(h // 2, 2, w // 2, 2, 3).mean(axis=(1, 3))
            tiles.append(np.pad(half, ((14, 2), (0, 2), (0, 0)), constant_values=1.0))
        strip = Image.fromarray((np.concatenate(tiles, axis=1) * 255 + 0.5).astype(np.uint8))
        draw = ImageDraw.Draw(strip)
        width = tiles[0].shape[1]
        for i, name in enumerate(names):
            label = f"{r['shader']} {name}" if i == 0 else (
                f"bl {r['ratio']:.2f}x 16 spp" if name == "bl" else name)
            draw.text((i * width + 2, 1), label, fill=(0, 0, 0))
        strips.append(strip)
    sheet = Image.new("RGB", (max(s.width for s in strips), sum(s.height for s in strips)),
                      (255, 255, 255))
    y = 0
    for strip in strips:
        sheet.paste(strip, (0, y))
        y += strip.height
    target.parent.mkdir(parents=True, exist_ok=True)
    # (a palette of 256 colours: a quarter of the bytes, no visible loss at this size)
    sheet.quantize(colors=256, dither=Image.Dither.NONE).save(target, optimize=True)
    return target


def _fallback(row: dict) -> str:
    """The fallback column: the local rule's points ("faded 8": faded to the mean beyond the
    lattice's window, "faded 8 x2" under the footprint taken twice as wide; "split 4": the
    searched result split between points and its closed forms), "cells" (the cell rule) or
    "no"."""
    if row.get("fallback_rule") == "cells":
        return "cells"
    if row.get("fallback_rule") in ("faded", "split"):
        fade = row.get("fade_scale") or 1.0
        return f"{row['fallback_rule']} {row['local_samples']}" + (
            f" x{fade:g}" if fade != 1.0 else "")
    return str(row["local_samples"] or "no")


def markdown(rows: list[dict]) -> str:
    head = ("| shader | style | bl / 16 spp | held-out | bl cost (1-spp shades) | "
            "bl / equal-cost ss | held-out | FLIP bl / 16 spp | contrast lost | fallback |")
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['shader']} | error: {' '.join(r['error'])} |" + " |" * 8)
            continue
        f = lambda v, d=2: "–" if v is None else f"{v:.{d}f}"  # noqa: E731
        lines.append(f"| {r['shader']} | {r['style']} | {f(r['ratio'])} | "
                     f"{f(r['ratio_heldout'])} | {f(r['cost'], 1)} | {f(r['ratio_equal_cost'])} | "
                     f"{f(r['ratio_equal_cost_heldout'])} | {f(r['flip_ratio_16spp'])} | "
                     f"{', '.join(r['contrast_loss']) or 'no'} | "
                     f"{_fallback(r)} |")
    moving = [r for r in rows if r.get("flicker_bl") is not None]
    if moving:
        lines += ["", "Flicker (camera paths dolly, rotate and pan, 8 frames at 128²; 0 moves "
                  "as the truth does):", "", "| shader | 1 spp | 16 spp | bl | bl / 16 spp |",
                  "|---|---|---|---|---|"]
        lines += [f"| {r['shader']} | {r['flicker_1spp']:.4f} | {r['flicker_16spp']:.4f} | "
                  f"{r['flicker_bl']:.4f} | {r['flicker_bl'] / r['flicker_16spp']:.2f} |"
                  for r in moving]
    ok = [r for r in rows if "error" not in r]
    if ok:
        lines.append("")
        lines.append(f"{sum(r['ratio'] <= 1.0 for r in ok)} of {len(ok)} at or below 16 spp "
                     f"(training), {sum(r['ratio'] <= 0.5 for r in ok)} at or below 0.5x; "
                     f"{sum((r['ratio_equal_cost'] or 9) <= 1.0 for r in ok)} of {len(ok)} at or "
                     "below the equal-cost supersampler.")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--preset", default="quick")
    parser.add_argument("--only", default="", help="comma-separated shader stems")
    parser.add_argument("--widths", default=None, help="clbl search --widths (default: its own)")
    parser.add_argument("--geometry", default="plane", help="clbl search --geometry")
    parser.add_argument("--motion", action="store_true",
                        help="clbl run with camera paths, for the flicker table")
    parser.add_argument("--out", type=Path, default=None,
                        help="default out/bench/styles, out/bench/suite with --suite (so that "
                             "the two runs' JSON stay apart)")
    parser.add_argument("--suite", action="store_true",
                        help="the paper's suite (shaders/*.glsl) instead of the styles")
    parser.add_argument("--docs", action="store_true",
                        help="also write docs/styles.md (docs/styles-W.md for --widths W other "
                             "than the default) and its picture under docs/images/")
    parser.add_argument("--tables-only", action="store_true",
                        help="no searches: the tables and pictures of DIR's last run")
    args = parser.parse_args()
    if args.out is None:
        args.out = ROOT / "out" / "bench" / ("suite" if args.suite else "styles")
    if args.tables_only:
        saved = json.loads((args.out / "styles.json").read_text())
        rows, args.size, args.preset, args.widths = (saved["rows"], saved["size"],
                                                     saved["preset"], saved["widths"])
        args.geometry = saved.get("geometry", "plane")
        args.motion = saved.get("motion", False)
    else:
        rows = searched(args)
    (args.out / "styles.md").write_text(markdown(rows))
    print(markdown(rows))
    sheet = contact_sheet(rows, args.out, args.out / "styles.png")
    if args.docs:
        write_docs(rows, sheet, args)


def searched(args) -> list[dict]:
    only = {s for s in args.only.split(",") if s}
    rows = []
    paths = (sorted((ROOT / "shaders").glob("*.glsl")) if args.suite
             else [CORPUS / rel for rel in SHADERS])
    for path in paths:
        if only and path.stem not in only:
            continue
        row = run(path, args.out / path.stem, args.size, args.preset, args.widths,
                  args.geometry, args.motion)
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "strip"}), flush=True)
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "styles.json").write_text(json.dumps(
            {"size": args.size, "preset": args.preset, "widths": args.widths,
             "geometry": args.geometry, "motion": args.motion, "rows": rows},
            indent=1) + "\n")
    return rows


def write_docs(rows: list[dict], sheet: Path, args) -> None:
    """docs/styles.md (or docs/suite.md) and its picture."""
    import shutil

    from clbl.bandlimit.widths import DEFAULT_MODEL_CHOICE, DEFAULT_SEARCH
    from clbl.device import get_device

    name = "suite" if args.suite else "styles"
    if args.widths and args.widths.split(",") != list(DEFAULT_SEARCH):
        name += "-" + args.widths.replace(",", "-")  # docs/styles-dataflow-moments.md
    if args.geometry != "plane":
        name += "-" + args.geometry  # docs/suite-sphere.md
    if getattr(args, "motion", False):
        name += "-motion"
    shutil.copy(sheet, ROOT / "docs" / "images" / f"{name}.png")
    (ROOT / "docs" / f"{name}.md").write_text(
        ("# The paper's suite at the default search\n\n" if args.suite else
         "# Shaders in other authors' styles at the default search\n\n")
        + f"Written by `python bench/styles.py --docs{' --suite' if args.suite else ''}` ("
        + ("shaders/*.glsl" if args.suite else "the pattern shaders of tests/conventions")
        + f", `clbl search --preset {args.preset}`, seed 0, tent, on the {args.geometry}, "
        f"{args.size}², widths {args.widths or ','.join(DEFAULT_SEARCH)}, one model per "
        f"{DEFAULT_MODEL_CHOICE}). Ratios are RMSE against "
        "the 2048-spp ground truth. The cost is bl's kernel time in one-sample shades, on "
        f"{get_device().description}. The equal-cost supersampler takes that many samples, "
        "rounded up (docs/evaluation.md). Costs come from one run each, and they shift "
        "when the machine is busy. fallback: the number of points of the local sampling "
        "rule (faded K: faded to the shader's mean beyond its lattice's window, xC: under the "
        "footprint taken C times as wide; split K: the "
        "searched result at K points, its closed forms under the rest of the footprint), or "
        "cells for the cell rule, where the search returned the whole shader under that rule "
        "(docs/method.md §4.5, §4.6, §5).\n\n"
        + markdown(rows)
        + "\n![truth, 1 spp, 16 spp and bl of each shader's first training view]"
        f"(images/{name}.png)\n")


if __name__ == "__main__":
    main()
