#!/usr/bin/env bash
# The order of a run's writes, syncs, renames and removals, from its system calls
# (docs/durability.md): a short run (kinematic, the oracle, an evaluation, a checkpoint every
# 10 trials), then the same run resumed from its checkpoint after trial 10, each under
#   strace -f -y -e trace=write,fsync,fdatasync,rename,renameat,renameat2,unlink,unlinkat
# printed one line per call with the paths relative to the run folder, consecutive writes to
# one file folded into one line, and a count of each kind of call at the end.
#
#   tools/strace-writes.sh [BIN]      # BIN: the visuomotor binary (default target/release/visuomotor)
#
# tests/experiment/write_order.rs checks the same order (every checkpoint after a sync of the
# files it names, every rename followed by a sync of its folder).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-target/release/visuomotor}")
command -v strace >/dev/null || { echo "strace-writes.sh: strace is not installed" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/s.toml" <<'EOF'
name = "writes"
trials = 30
rig = "kinematic"
seed = 5
oracle = true
checkpoint_every = 10
snapshots = [0, 30]
[evaluation]
every = 10
targets = 3
seed = 3
[learner]
units = 20
EOF
out="$work/out"
calls="trace=write,fsync,fdatasync,rename,renameat,renameat2,unlink,unlinkat"

# Print the calls of an strace log on files under $out, condensed.
condense() {
    awk -v root="$out/" '
    function rel(p) {
        if (index(p, root) == 1) return substr(p, length(root) + 1)
        if (p "/" == root) return "."
        return p
    }
    function flush() { if (wfile != "") { printf "  write      %-28s x%d, %d bytes\n", wfile, wn, wb; wfile = "" } }
    {
        sub(/^[0-9]+ +/, "")
        if ($0 ~ /= -1 /) next                       # failed: did nothing
        name = $0; sub(/\(.*/, "", name)
        if (name == "write" || name == "fsync" || name == "fdatasync") {
            if (match($0, /<[^>]*>/) == 0) next
            path = substr($0, RSTART + 1, RLENGTH - 2)
            if (index(path "/", root) != 1 && path != substr(root, 1, length(root) - 1)) next
            path = rel(path)
            if (name == "write") {
                n = $0; sub(/.*= /, "", n)
                if (path == wfile) { wn++; wb += n } else { flush(); wfile = path; wn = 1; wb = n }
                count["write"]++
                next
            }
            flush(); printf "  %-10s %s\n", name, path; count[name]++
        } else if (name ~ /^rename/ || name ~ /^unlink/) {
            split($0, q, "\"")
            if (name ~ /^rename/) {
                if (index(q[4], root) != 1) next
                flush(); printf "  %-10s %s -> %s\n", "rename", rel(q[2]), rel(q[4]); count["rename"]++
            } else {
                if (index(q[2], root) != 1) next
                flush(); printf "  %-10s %s\n", "unlink", rel(q[2]); count["unlink"]++
            }
        }
    }
    END {
        flush()
        printf "  calls:"; for (k in count) printf " %s %d", k, count[k]; printf "\n"
    }' "$1"
}

echo "== a run of $work/s.toml (30 trials, checkpoints after trials 10, 20 and the end; oracle/)"
strace -f -y -qq -e "$calls" -o "$work/run.log" "$bin" run "$work/s.toml" --out "$out" --quiet >/dev/null 2>&1
condense "$work/run.log"

# A folder whose last checkpoint is that of trial 10: the run again, SIGKILLed by the binary's
# test-only hook (src/experiment/output/fault.rs) just after the rename of its first checkpoint.
rm -rf "$out"
(VISUOMOTOR_FAULT=after-rename:checkpoint.json:1 "$bin" run "$work/s.toml" --out "$out" --quiet || true) >/dev/null 2>&1
echo "== the same run killed after its first checkpoint (trial 10), resumed: the cut-back of eval.csv and trials.csv, then on"
strace -f -y -qq -e "$calls" -o "$work/resume.log" "$bin" run --resume "$out" --quiet >/dev/null 2>&1
condense "$work/resume.log"
