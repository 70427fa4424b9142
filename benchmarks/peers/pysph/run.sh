#!/usr/bin/env bash
# galsph and PySPH side by side, in one invocation on this machine:
#   benchmarks/peers/pysph/run.sh [CASE...]   (from the repository root or anywhere)
# CASE is elliptical_drop, dam_break or taylor_green (default: all three); a case not named
# keeps its points in reports/performance/peers.json from the run before.
# 1. creates benchmarks/peers/pysph/.venv with PySPH 1.0b2 (setup.sh; compiles for minutes once);
# 2. runs PySPH's elliptical_drop example at nx = 20, 40, 80 and a Martin & Moyce dam break
#    (dam_break_mm.py, galsph's column and tank) at a/dx = 20 and 40, and its taylor_green
#    example (Re = 100, to t = 2) with its edac, tvf and wcsph schemes at nx = 20, 40, 80,
#    one thread on core 0;
# 3. measures them with galsph's error measures (measure.py) into reports/performance/peers.json;
# 4. runs `galsph --threads 1 compare` of each case on the same core, which adds PySPH's points
#    to reports/compare/<case>/ (tables and work-precision plots);
# 5. writes reports/performance/peers.md, the side-by-side table, and the vortex's runs into
#    references/taylor_green/pysph_1.0b2.csv (galsph's taylor_green study gates against EDAC's).
# Not part of `cargo test` or CI. Takes about an hour on the project's 2-core machine (the
# Taylor-Green vortex alone about 30 minutes).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
cd "$root"
"$here/setup.sh"
py="$here/.venv/bin/python"
work="$root/target/peers/pysph"
rm -rf "$work"
mkdir -p "$work" reports/performance
pin="taskset -c 0"
export OMP_NUM_THREADS=1
version="$("$py" -c 'import pysph; print(pysph.__version__)')"
points="$work/points.jsonl"
: > "$points"
cases="${*:-elliptical_drop dam_break taylor_green}"
for case in $cases; do
    case "$case" in
        elliptical_drop | dam_break | taylor_green) ;;
        *) echo "run.sh: unknown case '$case' (elliptical_drop, dam_break, taylor_green)" >&2
           exit 2 ;;
    esac
done
wants() { [[ " $cases " == *" $1 "* ]]; }
for nx in 20 40 80; do
    wants elliptical_drop || break
    echo "pysph: elliptical_drop --nx $nx"
    $pin "$py" -m pysph.examples.elliptical_drop --nx "$nx" -d "$work/ed_$nx" \
        --pfreq 100000000 > "$work/ed_$nx.out" 2>&1
    "$py" "$here/measure.py" drop "$work/ed_$nx" |
        "$py" -c "import json,sys; p=json.load(sys.stdin); p.update(code='PySPH $version', case='elliptical_drop', label='WCSPH (its elliptical_drop example), nx = $nx'); print(json.dumps(p))" >> "$points"
done
a=0.05715
for n in 20 40; do
    wants dam_break || break
    dx="$("$py" -c "print($a / $n)")"
    echo "pysph: dam_break_mm.py --dx $dx (a/dx = $n)"
    $pin "$py" "$here/dam_break_mm.py" --dx "$dx" -d "$work/db_$n" \
        --pfreq 100000000 > "$work/db_$n.out" 2>&1
    "$py" "$here/measure.py" dam "$work/db_$n" "$dx" |
        "$py" -c "import json,sys; p=json.load(sys.stdin); p.update(code='PySPH $version', case='dam_break', label='WCSPH (dam_break_mm.py), a/dx = $n'); print(json.dumps(p))" >> "$points"
done
# the example's own post-processing needs matplotlib, which is not installed: run its
# application only, with outputs about every 0.1 s (its dt is 0.25 h/(c0 + U), h = dx)
for nx in 20 40 80; do
    wants taylor_green || break
    pfreq="$("$py" -c "print(max(1, round(0.1 * 44 * $nx)))")"
    for scheme in edac tvf wcsph; do
        echo "pysph: taylor_green --scheme $scheme --nx $nx"
        $pin "$py" -c "from pysph.examples.taylor_green import TaylorGreen; TaylorGreen().run()" \
            --scheme "$scheme" --nx "$nx" --re 100 --tf 2.0 -d "$work/tg_${scheme}_$nx" \
            --pfreq "$pfreq" > "$work/tg_${scheme}_$nx.out" 2>&1
        "$py" "$here/measure.py" tg "$work/tg_${scheme}_$nx" 100 |
            "$py" -c "import json,sys; p=json.load(sys.stdin); p.update(code='PySPH $version', case='taylor_green', label='${scheme^^} (its taylor_green example), nx = $nx'); print(json.dumps(p))" >> "$points"
    done
done
"$py" - "$points" reports/performance/peers.json <<PY
import json, os, sys, platform, numpy, cython
points = [json.loads(l) for l in open(sys.argv[1])]
rerun = {p["case"] for p in points}
if os.path.exists(sys.argv[2]):
    points = [p for p in json.load(open(sys.argv[2])) if p["case"] not in rerun] + points
env = {"PySPH": "$version", "numpy": numpy.__version__, "Cython": cython.__version__,
       "Python": platform.python_version(), "options": "OMP_NUM_THREADS=1, no --openmp, "
       "taskset -c 0, default schemes of the examples (WCSPH, Gaussian kernel for the drop, "
       "Wendland quintic for the dam break; the Taylor-Green vortex's edac, tvf and wcsph "
       "schemes with its quintic spline)"}
for p in points:
    p.setdefault("environment", env)
json.dump(points, open(sys.argv[2], "w"), indent=2)
PY
echo "galsph: building"
cargo build --release --quiet
if wants elliptical_drop; then
    $pin target/release/galsph --threads 1 compare elliptical_drop
fi
# the dam break's nine default variants at a/dx = 40 and 4c0 on one thread would take an hour:
# the classic-SPH baseline and the default variant
if wants dam_break; then
    $pin target/release/galsph --threads 1 compare dam_break --approx mls_linear,symmetric_sph
fi
# the vortex's compare also runs the finest resolution at 2 and 4 c0 (about 20 minutes)
if wants taylor_green; then
    $pin target/release/galsph --threads 1 compare taylor_green \
        --approx mls_linear,symmetric_sph --stabiliser recommended,paper
    "$py" "$here/measure.py" tg-reference reports/performance/peers.json \
        references/taylor_green/pysph_1.0b2.csv
fi
"$py" "$here/measure.py" table reports/performance/peers.json reports/compare reports/performance/peers.md
echo "wrote reports/performance/peers.json, reports/performance/peers.md and reports/compare/"
echo "(regenerate the taylor_green study's report after a taylor_green run:"
echo " cargo run --release -- report taylor_green)"
