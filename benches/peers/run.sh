#!/usr/bin/env bash
# Our benchmarks and the peers' side by side, in one go:
#
#   benches/peers/run.sh
#
# 1. makes a virtual environment under <target>/peers-venv (once) and installs the peers' Python
#    packages there (numpy);
# 2. for every peer section below: runs our criterion benchmark of the same work and the peer's
#    script, and prints a table of our time, theirs and the ratio (theirs / ours) per case.
#
# <target> is $CARGO_TARGET_DIR, else ./target. Criterion keeps its estimates in
# <target>/criterion/<id with / as _>/new/estimates.json; "ours" is the median of that estimate.
# SKIP_CARGO_BENCH=1 reuses the estimates of the last cargo bench run instead of running it.
#
# A peer is one section: a function `peer_<name>` that prints lines `<our bench id> <ns>` (the
# peer's time for the same case), registered in PEERS with the criterion bench and filter that
# time our side. To add one (e.g. MuJoCo for the rapier arm): append its pip packages to
# PIP_PACKAGES, write `peer_mujoco` and add `"mujoco arm <filter>"` to PEERS.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
VENV=$TARGET/peers-venv
PIP_PACKAGES=(numpy)

# name  criterion-bench  criterion-filter
PEERS=(
  "numpy learn ^step/ng300/"
)

peer_numpy() {
  "$VENV/bin/python" "$ROOT/benches/peers/ng_step.py" 0 2000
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
  "$VENV/bin/python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["median"]["point_estimate"])' "$f"
}

fmt_us() {
  awk -v ns="$1" 'BEGIN { printf "%.2f us", ns / 1000 }'
}

setup_venv
rows=()
for entry in "${PEERS[@]}"; do
  read -r name bench filter <<<"$entry"
  echo "== $name: cargo bench --bench $bench -- '$filter'" >&2
  if [ -z "${SKIP_CARGO_BENCH:-}" ]; then
    cargo bench --bench "$bench" -- "$filter" >&2
  fi
  echo "== $name: peer" >&2
  while read -r id theirs; do
    [ -n "$id" ] || continue
    mine=$(ours "$id")
    ratio=$(awk -v a="$theirs" -v b="$mine" 'BEGIN { printf "%.0f", a / b }')
    rows+=("$(printf '| %-22s | %-8s | %12s | %12s | %7sx |' "$id" "$name" "$(fmt_us "$mine")" "$(fmt_us "$theirs")" "$ratio")")
  done < <("peer_$name")
done

printf '| %-22s | %-8s | %12s | %12s | %8s |\n' "case" "peer" "ours" "theirs" "ratio"
printf '|%s|%s|%s|%s|%s|\n' "------------------------" "----------" "--------------" "--------------" "----------"
for r in "${rows[@]}"; do
  echo "$r"
done
