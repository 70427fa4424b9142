"""Measures PySPH runs with galsph's error measures, and writes the side-by-side table.

    python measure.py drop OUTPUT_DIR        one JSON line: the elliptical drop's error
    python measure.py dam OUTPUT_DIR DX      one JSON line: the dam break's front error
    python measure.py tg OUTPUT_DIR RE       one JSON line: the Taylor-Green vortex's errors
    python measure.py table PEERS_JSON COMPARE_DIR OUT_MD
    python measure.py tg-reference PEERS_JSON OUT_CSV   the vortex's runs for galsph's study

The measures are those of galsph's cases (verification/src/cases/): for the drop, b from the
second moments, R sqrt(<(y - cy)^2> / <y0^2>), against the exact semi-axis (RK4 on Monaghan's
ODE, 20 000 steps), and from the extreme particle, R max|y| / max|y0|; for the dam break, the
RMS relative deviation of the surge front Z = x/a from Martin & Moyce for T <= 2.5, the front
being the largest x of fluid particles within 2h (h = 1.3 dx) of the floor that have another
fluid particle within 2h; for the Taylor-Green vortex (galsph's cases/taylor_green.rs), the
kinetic energy's decay rate, the least-squares slope of ln KE over the outputs after t = 0,
against the exact 16 pi^2 / Re, and PySPH's own L1 velocity error at the end (the mean of
| |v| - |v_e| | over the mean |v_e|, as its taylor_green example's post-processing defines it).
"""
import glob
import json
import math
import os
import re
import sys

import numpy as np
from pysph.solver.utils import load

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
A, G, HDX = 0.05715, 9.81, 1.3


def outputs(directory):
    files = [f for f in glob.glob(os.path.join(directory, "*"))
             if re.search(r"_\d+\.(hdf5|npz)$", f)]
    return sorted(files, key=lambda f: int(re.findall(r"_(\d+)\.", f)[-1]))


def run_seconds(directory):
    """The solver's own wall time ('Run took'), without PySPH's setup and compilation."""
    log = glob.glob(os.path.join(directory, "*.log"))[0]
    run = setup = None
    for line in open(log):
        m = re.search(r"Run took: ([0-9.]+) secs", line)
        if m:
            run = float(m.group(1))
        m = re.search(r"Setup took: ([0-9.]+) secs", line)
        if m:
            setup = float(m.group(1))
    return run, setup


def exact_b(t, radius=1.0, a0=100.0, steps=20000):
    r4 = radius ** 4

    def f(y):
        a, b, big_a = y
        return np.array([-big_a * a, big_a * b,
                         big_a * big_a * (a ** 4 - r4) / (a ** 4 + r4)])

    y = np.array([radius, radius, a0])
    dt = t / steps
    for _ in range(steps):
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        y = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y[1]


def drop(directory):
    files = outputs(directory)
    first, last = load(files[0]), load(files[-1])
    y0 = first["arrays"]["fluid"].y
    pa = last["arrays"]["fluid"]
    t = float(last["solver_data"]["t"])
    b = exact_b(t)
    y = pa.y
    b_m = math.sqrt(np.mean((y - y.mean()) ** 2) / np.mean(y0 ** 2))
    b_e = np.abs(y).max() / np.abs(y0).max()
    run, setup = run_seconds(directory)
    err_m, err_e = abs(b_m - b) / b, abs(b_e - b) / b
    return dict(particles=int(pa.get_number_of_particles()),
                steps=int(last["solver_data"]["count"]), end_time=t,
                wall_seconds=run, setup_seconds=setup, error=err_m,
                measures=dict(b_moments=err_m, b_extreme=err_e))


def front(x, y, dx):
    reach = 2.0 * HDX * dx
    cand = np.argsort(-x)
    for i in cand:
        if y[i] >= reach:
            continue
        d2 = (x - x[i]) ** 2 + (y - y[i]) ** 2
        d2[i] = np.inf
        if d2.min() < reach * reach:
            return x[i] / A
    return float("nan")


def interpolate(series, t):
    if t <= series[0][0]:
        return series[0][1]
    for (t0, v0), (t1, v1) in zip(series, series[1:]):
        if t <= t1:
            return v0 + (t - t0) / (t1 - t0) * (v1 - v0)
    return float("nan")


def experiment(series):
    path = os.path.join(ROOT, "references", "dam_break", "martin_moyce_1952_n2.csv")
    out = []
    for line in open(path):
        f = line.strip().split(",")
        if len(f) == 3 and f[0] == series:
            out.append((float(f[1]), float(f[2])))
    return out


def height(x, y, dx):
    """H = h/(n^2 a): the highest fluid particle within 0.1a of the left wall that has another
    fluid particle within 2h."""
    reach = 2.0 * HDX * dx
    for i in np.argsort(-y):
        if x[i] >= 0.1 * A:
            continue
        d2 = (x - x[i]) ** 2 + (y - y[i]) ** 2
        d2[i] = np.inf
        if d2.min() < reach * reach:
            return y[i] / (2.0 * A)
    return float("nan")


def deviation(series, exp, t_max, shift=0.0):
    devs = [(interpolate(series, t + shift) - v) / v for t, v in exp if t <= t_max]
    if not devs or any(math.isnan(d) for d in devs):
        return float("nan")
    return math.sqrt(sum(d * d for d in devs) / len(devs))


def best_shift(series, exp, t_max, limit=1.0):
    """The smallest RMS deviation over time shifts in [-limit, limit], step 0.001."""
    steps = int(round(limit / 1e-3))
    rms = [deviation(series, exp, t_max, k * 1e-3) for k in range(-steps, steps + 1)]
    rms = [r for r in rms if not math.isnan(r)]
    return min(rms) if rms else float("nan")


def dam(directory, dx):
    fronts, heights = [], []
    last = None
    for f in outputs(directory):
        d = load(f)
        pa = d["arrays"]["fluid"]
        t = float(d["solver_data"]["t"])
        fronts.append((t * math.sqrt(2 * G / A), front(pa.x, pa.y, dx)))
        heights.append((t * math.sqrt(G / A), height(pa.x, pa.y, dx)))
        last = d
    raw = deviation(fronts, experiment("front"), 2.5)
    measures = dict(front=raw, front_shifted=best_shift(fronts, experiment("front"), 2.5),
                    height=deviation(heights, experiment("height"), 2.4))
    run, setup = run_seconds(directory)
    return dict(particles=int(last["arrays"]["fluid"].get_number_of_particles()),
                steps=int(last["solver_data"]["count"]),
                end_time=float(last["solver_data"]["t"]),
                wall_seconds=run, setup_seconds=setup, error=raw, measures=measures)


def taylor_green(directory, re_):
    """The decay-rate error (signed, relative), the L1 velocity error at the end and the
    amplitude error of the kinetic energy at the end."""
    ts, kes, last = [], [], None
    for f in outputs(directory):
        d = load(f)
        pa = d["arrays"]["fluid"]
        ts.append(float(d["solver_data"]["t"]))
        kes.append(0.5 * float(np.sum(pa.m * (pa.u ** 2 + pa.v ** 2))))
        last = d
    ts, kes = np.array(ts), np.array(kes)
    exact = 16.0 * math.pi ** 2 / re_
    keep = (ts > 0) & (kes > 0) & np.isfinite(kes)
    ln = np.log(kes[keep] / kes[0])
    t = ts[keep]
    rate = -float(np.sum((t - t.mean()) * (ln - ln.mean())) / np.sum((t - t.mean()) ** 2))
    pa = last["arrays"]["fluid"]
    t_end = ts[-1]
    f = math.exp(-exact / 2.0 * t_end)
    ue = -f * np.cos(2 * math.pi * pa.x) * np.sin(2 * math.pi * pa.y)
    ve = f * np.sin(2 * math.pi * pa.x) * np.cos(2 * math.pi * pa.y)
    vmag, vmag_e = np.sqrt(pa.u ** 2 + pa.v ** 2), np.sqrt(ue ** 2 + ve ** 2)
    l1 = float(np.mean(np.abs(vmag - vmag_e)) / np.mean(vmag_e))
    run, setup = run_seconds(directory)
    err = abs(rate - exact) / exact
    return dict(particles=int(pa.get_number_of_particles()),
                steps=int(last["solver_data"]["count"]), end_time=t_end,
                wall_seconds=run, setup_seconds=setup, error=err,
                measures=dict(decay_rate=err, l1_velocity=l1),
                signed_decay_rate_error=(rate - exact) / exact,
                kinetic_ratio_error=float(kes[-1] / kes[0] / math.exp(-exact * t_end) - 1.0))


def fmt(x):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    if x == 0:
        return "0"
    a = abs(x)
    if 1e-3 <= a < 1e4:
        return f"{x:.{max(0, 2 - int(math.floor(math.log10(a))))}f}"
    return f"{x:.2e}"


def table(peers_json, compare_dir, out_md):
    peers = json.load(open(peers_json))
    lines = ["# galsph and PySPH side by side", "",
             "Generated by `benchmarks/peers/pysph/run.sh` (the README names it): PySPH's runs "
             "and galsph's `compare` runs of the same cases on the same machine, each on one "
             "thread pinned to the same core, one after the other. Errors are galsph's measures "
             "for both codes (`benchmarks/peers/pysph/measure.py`); PySPH's wall time is its "
             "solver's ('Run took', without its setup and compilation, listed below), galsph's "
             "that of building the scene and running it. galsph's cheapest run at an error is "
             "the cheapest of its `compare` runs whose error, and that of every finer run of "
             "its variant, is within PySPH's (as the compare reports count a target).", ""]
    meta = peers[0].get("environment", {}) if peers else {}
    if meta:
        lines += ["PySPH: " + ", ".join(f"{k} {v}" for k, v in meta.items()), ""]
    header = ["code", "case", "run", "particles", "steps", "wall (s)", "particle-steps/s",
              "wall s per simulated s", "measure", "error", "galsph's cheapest run at that error",
              "wall-time ratio galsph / PySPH"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    own = []
    for case in ["elliptical_drop", "dam_break", "taylor_green"]:
        metrics = os.path.join(compare_dir, case, "metrics.json")
        galsph = []
        if os.path.exists(metrics):
            c = json.load(open(metrics))["comparison"]
            for p in c["points"]:
                tr = p["trial"]
                if p["c0_multiple"] != 1.0:
                    continue
                # a failed run holds no error
                m = {k: v for k, v in tr.get("measures", [])} if tr["failure"] is None else {}
                g = dict(tr, label=c["labels"][p["variant"]], dx=p["dx"],
                         resolution=p["resolution"])
                g["measures"] = m
                galsph.append(g)

        def err(g, measure):
            v = g["measures"].get(measure)
            return float("inf") if v is None else v

        def holds(g, measure, error):
            return all(err(h, measure) <= error for h in galsph
                       if h["label"] == g["label"] and h["dx"] <= g["dx"])

        for p in [q for q in peers if q["case"] == case]:
            for measure, error in p.get("measures", {"default": p["error"]}).items():
                ok = [g for g in galsph if holds(g, measure, error)]
                best = min(ok, key=lambda g: g["wall_seconds"]) if ok else None
                cells = [p["code"], case, p["label"], str(p["particles"]), str(p["steps"]),
                         fmt(p["wall_seconds"]),
                         fmt(p["particles"] * p["steps"] / p["wall_seconds"]),
                         fmt(p["wall_seconds"] / p["end_time"]), measure, fmt(error),
                         f"{best['label']}, resolution {best['resolution']}: "
                         f"{fmt(best['wall_seconds'])} s, {fmt(err(best, measure))}"
                         if best else "none holds it",
                         fmt(best["wall_seconds"] / p["wall_seconds"]) if best else "—"]
                lines.append("| " + " | ".join(cells) + " |")
        for g in sorted(galsph, key=lambda g: (g["label"], g["wall_seconds"])):
            if not g["measures"] or not g["label"].startswith(
                    ("MLS W_V · cubic spline", "symmetric SPH")):
                continue
            for measure, error in g["measures"].items():
                own.append(["galsph", case, f"{g['label']}, resolution {g['resolution']}",
                            str(g["particles"]), str(g["steps"]), fmt(g["wall_seconds"]),
                            fmt(g["particles"] * g["steps"] / g["wall_seconds"]),
                            fmt(g["wall_seconds"] / g["end_time"]), measure, fmt(error), "", ""])
    lines += ["", "galsph's runs of the default variant and of symmetric SPH (the classic-SPH "
              "baseline) in the same run:", "",
              "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cells) + " |" for cells in own]
    lines += ["", "PySPH's setup (code generation and compilation, before its first step; the "
              "compiled code is cached, so it is short after the first run): "
              + ", ".join(f"{p['label']} {fmt(p.get('setup_seconds'))} s" for p in peers), ""]
    open(out_md, "w").write("\n".join(lines) + "\n")


def tg_reference(peers_json, out_csv):
    """PySPH's Taylor-Green runs as references/taylor_green/pysph_1.0b2.csv, which galsph's
    taylor_green study embeds (its gate against EDAC's decay-rate error)."""
    rows = ["# PySPH's taylor_green example, Re = 100, t = 2 s, one thread (written by "
            "benchmarks/peers/pysph/run.sh taylor_green)",
            "# scheme,nx,particles,steps,decay_rate_error,signed_decay_rate_error,"
            "l1_velocity,wall_seconds"]
    for p in json.load(open(peers_json)):
        if p["case"] != "taylor_green":
            continue
        scheme = p["label"].split(" ")[0].lower()
        nx = int(round(math.sqrt(p["particles"])))
        rows.append(",".join(str(x) for x in [
            scheme, nx, p["particles"], p["steps"], p["measures"]["decay_rate"],
            p["signed_decay_rate_error"], p["measures"]["l1_velocity"], p["wall_seconds"]]))
    open(out_csv, "w").write("\n".join(rows) + "\n")


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "drop":
        print(json.dumps(drop(sys.argv[2])))
    elif what == "dam":
        print(json.dumps(dam(sys.argv[2], float(sys.argv[3]))))
    elif what == "tg":
        print(json.dumps(taylor_green(sys.argv[2], float(sys.argv[3]))))
    elif what == "tg-reference":
        tg_reference(sys.argv[2], sys.argv[3])
    elif what == "table":
        table(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        sys.exit(f"measure.py: unknown command {what}")
