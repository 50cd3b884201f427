"""Load perigrain's outputs into pandas and numpy, check them against each other, redraw a figure.

    python examples/python/load_outputs.py --run RUN_DIR --study STUDY_DIR [--out OUT_DIR]

RUN_DIR is a `perigrain run` folder (summary.json, force.csv, nodes.csv); STUDY_DIR a study folder
(tests.csv, references.csv, fits.json, damage/*.png). Needs numpy, pandas and pillow only. CI runs
it on a small run and on docs/study-quick, so the formats it reads cannot drift from what the
program writes. Exits non-zero if a check fails.
"""

import argparse
import json
import re
import struct
import zlib
from collections import deque
from pathlib import Path

import numpy as np
import pandas as pd
from PIL import Image


def load_run(run: Path):
    """summary.json as a dict, force.csv and nodes.csv as data frames."""
    summary = json.loads((run / "summary.json").read_text())
    force = pd.read_csv(run / "force.csv")
    nodes = pd.read_csv(run / "nodes.csv")
    return summary, force, nodes


def read_png_16(path: Path) -> np.ndarray:
    """A damage field PNG (16-bit grey + alpha, no interlace) decoded exactly, as an array of shape
    (rows, columns, 2) of uint16: grey = broken bonds, alpha = initial bonds + 1 (0: no node).
    Written out here rather than left to an imaging library, which may reduce 16-bit grey+alpha to
    8 bits."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (16, 4, 0), f"{path}: not 16-bit grey+alpha"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    bpp, stride = 4, width * 4
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y] = cur
        prev = cur
    return out.view(">u2").reshape(height, width, 2).astype(np.uint16)


def damage_of(field: np.ndarray):
    """Damage per cell (NaN where there is no node) and the mask of nodes."""
    broken, alpha = field[..., 0].astype(float), field[..., 1].astype(int)
    node = alpha > 0
    initial = np.where(node, alpha - 1, 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.where(node & (initial > 0), broken / np.maximum(initial, 1), np.where(node, 0.0, np.nan))
    return d, node


# Nearest neighbours in grid cells (the damage PNG's pixels): 4 on the square grid, 6 on the
# triangular lattice, whose cell (i, j) sits at ((i + j/2)·a, j·a·√3/2).
NEIGHBOURS = {
    "square": ((1, 0), (-1, 0), (0, 1), (0, -1)),
    "triangular": ((1, 0), (-1, 0), (0, 1), (0, -1), (-1, 1), (1, -1)),
}


def fragments(d: np.ndarray, node: np.ndarray, threshold: float, lattice: str) -> int:
    """Connected sets of nodes with damage below T, nearest neighbours connected (what perigrain's
    flood fill counts, single nodes included)."""
    keep = node & (np.nan_to_num(d, nan=1.0) < threshold)
    seen = np.zeros_like(keep)
    count = 0
    for y, x in zip(*np.nonzero(keep)):
        if seen[y, x]:
            continue
        count += 1
        seen[y, x] = True
        todo = deque([(y, x)])
        while todo:
            cy, cx = todo.popleft()
            for di, dj in NEIGHBOURS[lattice]:
                ny, nx = cy + dj, cx + di
                if 0 <= ny < keep.shape[0] and 0 <= nx < keep.shape[1] and keep[ny, nx] and not seen[ny, nx]:
                    seen[ny, nx] = True
                    todo.append((ny, nx))
    return count


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--run", type=Path, required=True)
    ap.add_argument("--study", type=Path, required=True)
    ap.add_argument("--out", type=Path, default=Path("target/python-example"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    # A run: the peak in summary.json is the largest force of force.csv (which is sampled every
    # record_every steps, so at most equal), and nodes.csv has one row per node.
    summary, force, nodes = load_run(args.run)
    assert len(nodes) == summary["node_count"], (len(nodes), summary["node_count"])
    assert force["force"].max() <= summary["peak_force"] * (1 + 1e-12)
    assert force["force"].max() >= 0.9 * summary["peak_force"], "force.csv misses the peak"
    print(f"run {summary['scene']}: {summary['node_count']} nodes, peak {summary['peak_force']:.4e} N/m, "
          f"{summary['fragment_count']} fragments, t10 {summary['t_n']['t10']:.4f}")

    # A study: each point's mean strength ratio recomputed from tests.csv is fits.json's.
    tests = pd.read_csv(args.study / "tests.csv")
    fits = json.loads((args.study / "fits.json").read_text())
    ok = tests[tests["status"] == "ok"]
    for p in fits["points"]:
        mine = ok[ok["point"] == p["point"]]["sigma_t_over_sigma_th"].mean()
        assert abs(mine - p["mean_sigma_ratio"]) <= 1e-12 * abs(mine), (p["label"], mine, p["mean_sigma_ratio"])
    print(f"study {fits['study']}: {len(ok)} tests, mean σ_t/σ_th per point "
          + ", ".join(f"{p['label']} {p['mean_sigma_ratio']:.4f}" for p in fits["points"]))

    # The damage fields decode exactly: the fragments found on the decoded field at the study's T
    # are the runs' own count. The lattice: named in the base scene, or the square grid of a
    # version-1 scene naming none (the triangular lattice from version 2 on).
    study_ron = (args.study / "study.ron").read_text()
    base_version = re.search(r"Scene\(\s*version: (\d+)", study_ron)
    named = re.search(r"lattice: (?:Some\()?(Square|Triangular)", study_ron)
    if named:
        lattice = named.group(1).lower()
    else:
        lattice = "square" if base_version and base_version.group(1) == "1" else "triangular"
    checked = 0
    for _, row in ok.head(20).iterrows():
        field = read_png_16(args.study / "damage" / f"p{int(row['point']):03d}_s{int(row['sample']):05d}.png")
        d, node = damage_of(field)
        assert np.nanmax(d) <= 1.0 and np.nanmin(d) >= 0.0
        n = fragments(d, node, fits["damage_threshold"], lattice)
        assert n == row["fragment_count"], (row["point"], row["sample"], n, row["fragment_count"])
        checked += 1
    print(f"damage fields ({lattice} lattice): {checked} decoded, their fragment counts equal to tests.csv's")

    # One figure redrawn: the last decoded damage field, grey levels, as a PNG.
    img = np.where(node, 255 - np.round(255 * np.nan_to_num(d)), 255).astype(np.uint8)
    Image.fromarray(img[::-1], mode="L").resize((img.shape[1] * 4, img.shape[0] * 4), Image.NEAREST).save(
        args.out / "damage.png")
    # And the mean strength ratio per point, as a CSV a spreadsheet opens.
    ok.groupby("point")["sigma_t_over_sigma_th"].agg(["count", "mean", "sem"]).to_csv(args.out / "strength.csv")
    print(f"wrote {args.out / 'damage.png'} and {args.out / 'strength.csv'}")


if __name__ == "__main__":
    main()
