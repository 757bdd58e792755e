#!/usr/bin/env bash
# Our benchmarks and the peers' side by side, in one go:
#
#   benches/peers/run.sh
#
# 1. makes a virtual environment under <target>/peers-venv (once) and installs the peers' Python
#    packages there (numpy, mujoco);
# 2. for every peer section below: runs our criterion benchmark of the same work and the peer's
#    script, and prints a table of our time, theirs and the ratio (theirs / ours) per case.
#
# <target> is $CARGO_TARGET_DIR, else ./target. Criterion keeps its estimates in
# <target>/criterion/<id>/new/estimates.json (<id> with / as _ for a bench_function id like
# step/ng300/t0, as <group>/<function> for a benchmark group like move_1rad/rapier); "ours" is
# the median of that estimate. SKIP_CARGO_BENCH=1 reuses the estimates of the last cargo bench
# run instead of running it; PEERS_ONLY="numpy mujoco" (a subset) runs only those sections.
#
# A peer is one section: a function `peer_<name>` that prints lines `<our bench id> <ns>` (the
# peer's time for the same case), registered in PEERS with the criterion bench and filter that
# time our side. To add one: append its pip packages to PIP_PACKAGES, write `peer_<name>` and
# add `"<name> <bench> <filter>"` to PEERS.
#
# Peers:
#   numpy   benches/peers/ng_step.py: the neural-gas training step, N = 300, t = 0 and 2000
#   mujoco  benches/peers/arm_move.py: assets/puma562.urdf loaded unmodified by MuJoCo, one
#           settled 1-rad move on joints 1-3 with our servos, cycle, physics rate and settle rule
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
VENV=$TARGET/peers-venv
PIP_PACKAGES=(numpy mujoco)

# name  criterion-bench  criterion-filter
PEERS=(
  "numpy learn ^step/ng300/"
  "mujoco arm ^move_1rad/rapier$"
)

peer_numpy() {
  "$VENV/bin/python" "$ROOT/benches/peers/ng_step.py" 0 2000
}

peer_mujoco() {
  "$VENV/bin/python" "$ROOT/benches/peers/arm_move.py"
}

setup_venv() {
  if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
  fi
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "${PIP_PACKAGES[@]}"
}

# Median of our criterion estimate for bench id $1, in ns.
ours() {
  local f="$TARGET/criterion/${1//\//_}/new/estimates.json"
  [ -f "$f" ] || f="$TARGET/criterion/$1/new/estimates.json"
  "$VENV/bin/python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["median"]["point_estimate"])' "$f"
}

# A time in ns as us, or as ms from 1 ms on.
fmt_time() {
  awk -v ns="$1" 'BEGIN { if (ns >= 1e6) printf "%.3f ms", ns / 1e6; else printf "%.2f us", ns / 1000 }'
}

setup_venv
rows=()
for entry in "${PEERS[@]}"; do
  read -r name bench filter <<<"$entry"
  if [ -n "${PEERS_ONLY:-}" ] && [[ " $PEERS_ONLY " != *" $name "* ]]; then
    continue
  fi
  echo "== $name: cargo bench --bench $bench -- '$filter'" >&2
  if [ -z "${SKIP_CARGO_BENCH:-}" ]; then
    cargo bench --bench "$bench" -- "$filter" >&2
  fi
  echo "== $name: peer" >&2
  while read -r id theirs; do
    [ -n "$id" ] || continue
    mine=$(ours "$id")
    ratio=$(awk -v a="$theirs" -v b="$mine" 'BEGIN { r = a / b; if (r >= 10) printf "%.0f", r; else printf "%.2f", r }')
    rows+=("$(printf '| %-22s | %-8s | %12s | %12s | %7sx |' "$id" "$name" "$(fmt_time "$mine")" "$(fmt_time "$theirs")" "$ratio")")
  done < <("peer_$name")
done

# ratio = theirs / ours: how many times faster we are (below 1: slower).
printf '| %-22s | %-8s | %12s | %12s | %8s |\n' "case" "peer" "ours" "theirs" "ratio"
printf '|%s|%s|%s|%s|%s|\n' "------------------------" "----------" "--------------" "--------------" "----------"
for r in "${rows[@]}"; do
  echo "$r"
done
