#!/usr/bin/env bash
# Host yardstick for `mimic bench pose` (BENCHMARKS.md, "Pose"): times, in
# alternating rounds on the same CPU, the C-style Waters loop
# (tools/bench/waters_loop.c: every muscle visits all 2646 corner records, as
# Waters' original C does; written from ../shared/reference/waters/FORMAT.md)
# and our pose of the same mesh, and prints the medians and their ratio. A
# slower host slows both; a regression of ours shows as a smaller ratio.
#
# Before timing, the C loop's positions after the 18 muscles at 1.0 are
# compared bit for bit with golden/muscles.json (made by the original C): if
# they differ, the yardstick is not measuring the C's work and the script stops.
#
# usage: tools/bench/pose_yardstick.sh [ROUNDS=5] [ITERATIONS=3000]
#   MIMIC_SHARED=DIR     the reference data (default ../shared)
#   MIMIC_BIN=PATH       the mimic binary to time (default: builds target/release/mimic)
#   MIMIC_COMPARE_BIN=PATH  a second mimic binary (e.g. an older commit's),
#                        timed in the same rounds
#   MIMIC_BENCH_CPU=N    pin every run to CPU N with taskset (default 1; "" to not pin)
# Needs gcc, python3 and, for pinning, taskset. Prints one line per round, then
# the medians. Nothing here is a test: it only measures.
set -euo pipefail
cd "$(dirname "$0")/../.."

rounds=${1:-5}
iterations=${2:-3000}
shared=${MIMIC_SHARED:-../shared}
data=$shared/reference/waters/data/glut-3.7-geoface
golden=$shared/reference/waters/golden
if [ ! -f "$data/faceline.dat" ] || [ ! -f "$golden/muscles.json" ]; then
    echo "pose_yardstick: no Waters reference data under $shared/reference/waters" >&2
    exit 2
fi

if [ -z "${MIMIC_BIN:-}" ]; then
    cargo build --release --quiet --bin mimic
    MIMIC_BIN=target/release/mimic
fi
compare=${MIMIC_COMPARE_BIN:-}

pin=()
cpu=${MIMIC_BENCH_CPU-1}
if [ -n "$cpu" ] && command -v taskset >/dev/null 2>&1; then
    pin=(taskset -c "$cpu")
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gcc -O2 -std=c99 -ffp-contract=off tools/bench/waters_loop.c -lm -o "$work/waters_loop"

# The C loop must do the C's work: same positions, bit for bit.
"$work/waters_loop" check "$data" >"$work/corners.txt"
python3 - "$golden" "$work/corners.txt" <<'EOF'
import json, struct, sys
golden, corners = sys.argv[1], sys.argv[2]
f32 = lambda x: struct.unpack("f", struct.pack("f", float(x)))[0]
want = json.load(open(golden + "/muscles.json"))["all_18_at_1.0_positions"]
triangles = json.load(open(golden + "/neutral.json"))["triangles"]
rows = [line.split() for line in open(corners)]
assert len(rows) == 3 * len(triangles), (len(rows), len(triangles))
bad = sum(
    f32(rows[3 * i + j][c]) != f32(want[w][c])
    for i, t in enumerate(triangles)
    for j, w in enumerate(t)
    for c in range(3)
)
if bad:
    sys.exit(f"pose_yardstick: the C loop differs from the golden C output in {bad} floats")
print(f"C loop checked: {len(rows)} corners equal to golden all_18_at_1.0 bit for bit")
EOF

# "pose (...)  25.30 µs" from `mimic bench pose`; "total 239.34 us" from the C loop.
ours() {
    "${pin[@]}" "$1" bench pose --model "waters:$data" --iterations "$iterations" |
        awk '/^ *pose \(/ { for (i = 1; i <= NF; i++) if ($(i + 1) == "µs") { print $i; exit } }'
}
c_loop() {
    "${pin[@]}" "$work/waters_loop" time "$data" "$iterations" | awk '$1 == "total" { print $2 }'
}

echo "host: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "pinned: ${pin[*]:-no}; $iterations timed calls per figure; medians in µs"
c_all=()
ours_all=()
cmp_all=()
for r in $(seq 1 "$rounds"); do
    c=$(c_loop)
    o=$(ours "$MIMIC_BIN")
    line="round $r: C loop $c  mimic $o"
    c_all+=("$c")
    ours_all+=("$o")
    if [ -n "$compare" ]; then
        x=$(ours "$compare")
        cmp_all+=("$x")
        line="$line  compare $x"
    fi
    echo "$line"
done

python3 - "${c_all[*]}" "${ours_all[*]}" "${cmp_all[*]:-}" <<'EOF'
import statistics, sys
c = [float(x) for x in sys.argv[1].split()]
o = [float(x) for x in sys.argv[2].split()]
x = [float(v) for v in sys.argv[3].split()] if sys.argv[3].strip() else []
mc, mo = statistics.median(c), statistics.median(o)
print(f"median C loop (18 muscles + normals): {mc:.1f} µs")
print(f"median mimic bench pose (Waters):     {mo:.2f} µs")
print(f"ratio C loop / mimic:                 {mc / mo:.1f}x")
if x:
    mx = statistics.median(x)
    print(f"median compare binary:                {mx:.2f} µs  (mimic / compare {mo / mx:.2f}x)")
    print(f"ratio C loop / compare:               {mc / mx:.1f}x")
EOF
