"""Benchmark: the corner-finder (faithful and improved) against generic OpenCV tools on
synthetic 18 x 18 windows.

Windows: antialiased two-level wedges, Gaussian noise 1/60 of the 1 V range, 4-bit
reads, vertex within 1.5 px of the window centre, inside angle 60-150 degrees, any
orientation, contrast 0.5 and 0.2 of the range. Every method sees the same window
read with the clips SETCLIP chooses; planexec reads its own windows (two reads: open
clips, then SETCLIP's) and its time includes them, the OpenCV timings are the
detector alone. Times are CPU time of this process (time.process_time), which the
other jobs on a shared machine disturb less than wall-clock time; each method times
its own passes over the windows, 50 at a time, the methods taking turns, all the
windows ``--rounds`` times (default 3), so that a shared machine's load falls on all
of them alike.

Figures per method and contrast: median and p95 vertex error (px, over the windows
answered), share of windows answered with a corner, microseconds per window and,
for the methods that can match a form, the share of wrong corners accepted when the
query's form differs from the window's by 15-45 degrees on a side (TOLER = 1 - cos 6
deg). ``time_ratio_to_opencv`` (per contrast, and the larger of the two) is the improved
finder's time per window over goodFeaturesToTrack + cornerSubPix's on the same windows
in the same run (target below 3). ``kernels`` says which path the finder's per-window
kernels took for the figures: numba (the ``fast`` extra) when installed, else numpy;
with numba the windows are also timed on the numpy reference path, in turn, and
``time_ratio_to_opencv_by_kernels`` gives the ratio of both (PLANEXEC_KERNELS=numpy
times the numpy path alone). OpenCV's line segment detector runs at scale 1, on
the window as read (its default 0.8 would first shrink the 18 x 18 window). Prints one
JSON object on its last line.

    python bench/corner_finder.py            # 2000 windows per contrast
    python bench/corner_finder.py --quick    # 200
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Callable

import cv2
import numpy as np

from planexec.perception import ArrayImage, FeatureQuery, Window, find_feature
from planexec.perception.corner import compiled
from planexec.perception.corner.histogram import histo, openclip, setclip
from planexec.perception.synthetic import CornerCase, random_corner, unit

NOISE = 1.0 / 60.0
CHUNK = 50
"""Windows per timed pass: the methods take turns this often."""
TOLER = 1.0 - math.cos(math.radians(6.0))
Answer = tuple[float, float] | None


def kernel_paths() -> tuple[str, ...]:
    """The corner-finder's kernel paths to time: numba first when installed (unless
    PLANEXEC_KERNELS=numpy), then the numpy reference."""
    if os.environ.get(compiled.ENV, "").strip().lower() == "numpy" or not (
            compiled.numba_available()):
        return ("numpy",)
    return ("numba", "numpy")


def setclip_read(case: CornerCase, seed: int) -> tuple[np.ndarray, Window]:
    """The window as the corner-finder sees it after SETCLIP, for the OpenCV tools."""
    img = ArrayImage(case.volts, NOISE, seed)
    win = Window(*case.window_centre)
    clips = setclip(histo(img.read_window(win, openclip())))
    return img.read_window(win, clips), win


def gftt(win8: np.ndarray) -> Answer:
    pts = cv2.goodFeaturesToTrack(win8, maxCorners=1, qualityLevel=0.01, minDistance=3,
                                  blockSize=3)
    if pts is None:
        return None
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 40, 0.001)
    pts = cv2.cornerSubPix(win8.astype(np.float32), pts.astype(np.float32), (4, 4),
                           (-1, -1), crit)
    return float(pts[0, 0, 0]), float(pts[0, 0, 1])


def make_lsd() -> Callable[[np.ndarray], tuple[Answer, tuple | None]] | None:
    try:
        lsd = cv2.createLineSegmentDetector(cv2.LSD_REFINE_STD, 1.0)  # scale 1 (above)
    except (AttributeError, cv2.error):
        return None

    def run(win8: np.ndarray) -> tuple[Answer, tuple | None]:
        lines = lsd.detect(win8)[0]
        if lines is None or len(lines) < 2:
            return None, None
        segs = lines.reshape(-1, 4).astype(np.float64)
        lengths = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
        order = np.argsort(-lengths)
        a = segs[order[0]]
        da = unit(math.atan2(a[3] - a[1], a[2] - a[0]))
        for k in order[1:]:
            b = segs[k]
            db = unit(math.atan2(b[3] - b[1], b[2] - b[0]))
            det = da[0] * db[1] - da[1] * db[0]
            if abs(det) < math.sin(math.radians(20)):
                continue
            t = ((b[0] - a[0]) * db[1] - (b[1] - a[1]) * db[0]) / det
            v = (a[0] + t * da[0], a[1] + t * da[1])
            # Sides from the vertex toward each segment's far end.
            sides = []
            for s in (a, b):
                e = max(((s[0], s[1]), (s[2], s[3])), key=lambda p: math.dist(p, v))
                sides.append(unit(math.atan2(e[1] - v[1], e[0] - v[0])))
            return v, tuple(sides)
        return None, None

    return run


def form_ok(sides: tuple, form: tuple) -> bool:
    """COLT's both-sides test, in either order (LSD does not know first from second)."""
    def ok(s, f):
        return 1.0 - (s[0] * f[0] + s[1] * f[1]) <= TOLER
    a, b = sides
    return (ok(a, form[0]) and ok(b, form[1])) or (ok(a, form[1]) and ok(b, form[0]))


def wrong_form(case: CornerCase, rng: np.random.Generator) -> tuple:
    """The case's form with one or both sides turned by 15-45 degrees, still a corner."""
    (a, b) = case.sides
    ta, tb = math.atan2(a[1], a[0]), math.atan2(b[1], b[0])
    turn = math.radians(rng.uniform(15, 45)) * (1 if rng.integers(2) else -1)
    which = rng.integers(3)
    if which in (0, 2):
        ta += turn
    if which in (1, 2):
        tb += turn if which == 1 else -turn
    fa, fb = unit(ta), unit(tb)
    if fa[0] * fb[1] - fa[1] * fb[0] <= 0:
        fa, fb = unit(ta - 2 * turn), fb
    return fa, fb


def summary(errs: list[float], answered: int, n: int, us: float) -> dict:
    e = np.asarray(errs) if errs else np.asarray([np.nan])
    return {"median_px": round(float(np.median(e)), 4),
            "p95_px": round(float(np.percentile(e, 95)), 4),
            "found": round(answered / n, 4), "us_per_window": round(us, 1)}


def finder_pass(cases: list[CornerCase], seed: int, q: FeatureQuery, lo: int,
                hi: int) -> tuple[list, float]:
    """The finder on windows lo to hi, each read afresh with its own noise seed (the
    same reads on every pass): the features and the CPU time of the finder calls."""
    feats, t = [], 0.0
    for k in range(lo, min(hi, len(cases))):
        c = cases[k]
        img = ArrayImage(c.volts, NOISE, seed * 100003 + k)
        win = Window(*c.window_centre)
        t0 = time.process_time()
        feats.append(find_feature(img, win, q).feature)
        t += time.process_time() - t0
    return feats, t


def run_contrast(contrast: float, n: int, seed: int, lsd, rounds: int) -> dict:
    rng = np.random.default_rng(seed)
    cases = [random_corner(rng, contrast) for _ in range(n)]
    out: dict[str, dict] = {}
    paths = kernel_paths()
    for path in paths:  # numba's import and compiled-code load, outside the timing
        compiled.use(path)
        for method in ("faithful", "improved"):
            find_feature(ArrayImage(cases[0].volts, NOISE, 0), Window(*cases[0].window_centre),
                         FeatureQuery(method=method))
    reads = [setclip_read(c, seed * 100003 + k) for k, c in enumerate(cases)]
    wins8 = [(win * 17).astype(np.uint8) for win, _ in reads]
    t_gftt = 0.0
    for method in ("faithful", "improved"):
        errs, answered = [], 0
        t = dict.fromkeys(paths, 0.0)
        q = FeatureQuery(method=method)
        got: dict[str, list] = {path: [] for path in paths}
        for r, lo in itertools.product(range(rounds), range(0, n, CHUNK)):
            # Each path, then OpenCV, on its own pass over the same CHUNK windows, chunk
            # after chunk, round after round: a shared machine's load falls on all
            # alike, and no method runs with another's code and data in the caches.
            for path in paths:
                compiled.use(path)
                feats, dt = finder_pass(cases, seed, q, lo, lo + CHUNK)
                t[path] += dt
                if r == 0:
                    got[path].extend(feats)
            if method == "improved":
                t0 = time.process_time()
                for w8 in wins8[lo:lo + CHUNK]:
                    gftt(w8)
                t_gftt += time.process_time() - t0
        for c, f in zip(cases, got[paths[0]], strict=True):
            if f is not None and not f.is_line:
                answered += 1
                errs.append(math.dist(f.vertex, c.vertex))
        apart = max([0.0, *(math.dist(g.vertex, f.vertex) for path in paths[1:]
                            for f, g in zip(got[paths[0]], got[path], strict=True)
                            if f is not None and g is not None)])
        compiled.use(paths[0])
        out[f"planexec_{method}"] = summary(errs, answered, n,
                                            t[paths[0]] / (n * rounds) * 1e6)
        out[f"planexec_{method}"]["kernels"] = paths[0]
        if len(paths) > 1:
            out[f"planexec_{method}"]["us_per_window_by_kernels"] = {
                path: round(t[path] / (n * rounds) * 1e6, 1) for path in paths}
            out[f"planexec_{method}"]["kernels_max_vertex_apart_px"] = round(apart, 6)
        # Form match: the right form must be found, a wrong one rejected.
        right = wrong = 0
        frng = np.random.default_rng(seed + 1)
        for k, c in enumerate(cases):
            win = Window(*c.window_centre)
            good = find_feature(ArrayImage(c.volts, NOISE, seed * 7 + k), win, FeatureQuery(
                method=method, inside=c.inside, form=c.sides, tolerance=TOLER))
            right += good.found
            bad = find_feature(ArrayImage(c.volts, NOISE, seed * 11 + k), win, FeatureQuery(
                method=method, inside=c.inside, form=wrong_form(c, frng), tolerance=TOLER))
            wrong += bad.found
        out[f"planexec_{method}"]["found_with_form_match"] = round(right / n, 4)
        out[f"planexec_{method}"]["wrong_accepted"] = round(wrong / n, 4)
    errs, answered = [], 0
    for c, (_, w), w8 in zip(cases, reads, wins8, strict=True):
        v = gftt(w8)
        if v is not None:
            answered += 1
            errs.append(math.dist((v[0] + w.lside, v[1] + w.fline), c.vertex))
    out["opencv_gftt_cornersubpix"] = summary(errs, answered, n, t_gftt / (n * rounds) * 1e6)
    if lsd is None:
        out["opencv_lsd_intersection"] = {"unavailable": "cv2.createLineSegmentDetector "
                                          "is missing in this OpenCV"}
    else:
        errs, answered, t, wrong = [], 0, 0.0, 0
        frng = np.random.default_rng(seed + 1)
        for c, (win, w) in zip(cases, reads, strict=True):
            w8 = (win * 17).astype(np.uint8)
            t0 = time.process_time()
            v, sides = lsd(w8)
            t += time.process_time() - t0
            bad_form = wrong_form(c, frng)
            if v is not None:
                answered += 1
                errs.append(math.dist((v[0] + w.lside, v[1] + w.fline), c.vertex))
                wrong += form_ok(sides, bad_form)
        out["opencv_lsd_intersection"] = summary(errs, answered, n, t / n * 1e6)
        out["opencv_lsd_intersection"]["wrong_accepted"] = round(wrong / n, 4)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="200 windows per contrast")
    ap.add_argument("-n", type=int, default=None, help="windows per contrast")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3,
                    help="timed passes of every method over the windows (default 3)")
    args = ap.parse_args(argv)
    n = args.n or (200 if args.quick else 2000)
    lsd = make_lsd()
    t0, w0 = time.process_time(), time.perf_counter()
    result = {"bench": "corner_finder", "windows_per_contrast": n, "noise": round(NOISE, 5),
              "toler": round(TOLER, 6), "seed": args.seed,
              "rounds": args.rounds,
              "contrast": {str(c): run_contrast(c, n, args.seed + i, lsd, args.rounds)
                           for i, c in enumerate((0.5, 0.2))}}
    result["cpu_seconds"] = round(time.process_time() - t0, 1)
    result["wall_seconds"] = round(time.perf_counter() - w0, 1)
    imp = result["contrast"]
    ratios = {c: round(m["planexec_improved"]["us_per_window"]
                       / m["opencv_gftt_cornersubpix"]["us_per_window"], 2)
              for c, m in imp.items()}
    result["time_ratio_to_opencv"] = max(ratios.values())
    result["time_ratio_to_opencv_by_contrast"] = ratios
    result["kernels"] = kernel_paths()[0]
    by_path: dict[str, float] = {}
    for m in imp.values():
        for path, us in m["planexec_improved"].get(
                "us_per_window_by_kernels", {result["kernels"]: m["planexec_improved"][
                    "us_per_window"]}).items():
            r = round(us / m["opencv_gftt_cornersubpix"]["us_per_window"], 2)
            by_path[path] = max(by_path.get(path, 0.0), r)
    result["time_ratio_to_opencv_by_kernels"] = by_path
    if not compiled.numba_available():
        result["kernels_note"] = compiled.MISSING
    result["targets"] = {
        "c0.5_median_le_0.08": imp["0.5"]["planexec_improved"]["median_px"] <= 0.08,
        "c0.5_p95_le_0.2": imp["0.5"]["planexec_improved"]["p95_px"] <= 0.2,
        "c0.2_p95_le_0.5": imp["0.2"]["planexec_improved"]["p95_px"] <= 0.5,
        "found_ge_0.99": min(imp[c]["planexec_improved"]["found"] for c in imp) >= 0.99,
        "wrong_le_0.001": max(imp[c]["planexec_improved"]["wrong_accepted"]
                              for c in imp) <= 0.001,
        "time_ratio_to_opencv_lt_3": result["time_ratio_to_opencv"] < 3.0,
        "found_1": min(imp[c]["planexec_improved"]["found"] for c in imp) >= 1.0,
        "wrong_0": max(imp[c]["planexec_improved"]["wrong_accepted"] for c in imp) == 0.0,
    }
    for c, methods in result["contrast"].items():
        for name, fig in methods.items():
            print(f"contrast {c:>4} {name:28s} {fig}", file=sys.stderr)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
