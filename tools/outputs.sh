#!/usr/bin/env bash
# Every output of every scenario in scenarios/ on the kinematic rig, and the 1000-trial rapier
# Fig. 7 run, written by one visuomotor binary into one folder, so that two builds can be
# compared file by file (issue 28's "byte-identical before and after"):
#
#   tools/outputs.sh BIN OUT          # run everything with BIN into OUT
#   tools/outputs.sh --compare A B    # compare two such folders (exit 1 on any difference)
#
# Compared: trials.csv, eval.csv, network/*.csv, sweep.csv, sweep-stats.csv byte for byte, and
# summary.json but its wall_time_s. learner_state.json and checkpoint.json are listed apart
# (their encoding may change between schema versions; their values are compared by the tests).
set -euo pipefail
if [ "${1:-}" = --compare ]; then
    a=$(realpath "$2"); b=$(realpath "$3"); bad=0; n=0
    while IFS= read -r f; do
        rel=${f#"$a"/}
        n=$((n + 1))
        case "$rel" in
        */summary.json|summary.json)
            if ! diff <(grep -v '"wall_time_s"' "$f") <(grep -v '"wall_time_s"' "$b/$rel") >/dev/null 2>&1; then
                echo "differs: $rel"; bad=1
            fi ;;
        *)
            if ! cmp -s "$f" "$b/$rel"; then echo "differs: $rel"; bad=1; fi ;;
        esac
    done < <(find "$a" -type f \( -name trials.csv -o -name eval.csv -o -name sweep.csv \
        -o -name sweep-stats.csv -o -name summary.json -o -path '*/network/*.csv' \) | sort)
    extra=$(cd "$b" && find . -type f \( -name trials.csv -o -name eval.csv -o -name sweep.csv \
        -o -name summary.json -o -path '*/network/*.csv' \) | sort | while read -r f; do
            [ -e "$a/$f" ] || echo "$f"; done)
    if [ -n "$extra" ]; then echo "only in $b: $extra"; bad=1; fi
    echo "$n files compared; $( [ $bad = 0 ] && echo 'all identical' || echo 'DIFFERENCES' )"
    exit $bad
fi
bin=$(realpath "$1"); out=$(realpath -m "$2")
cd "$(dirname "$0")/.."
mkdir -p "$out/scenarios"
for f in scenarios/*.toml; do
    name=$(basename "$f" .toml)
    # The same file on the kinematic rig (a copy beside the original, so relative paths hold).
    k="scenarios/.kinematic-$name.toml"
    sed -E 's/^rig *= *"[a-z]+"/rig = "kinematic"/' "$f" > "$k"
    grep -q '^rig = "kinematic"' "$k" || printf 'rig = "kinematic"\n%s' "$(cat "$k")" > "$k"
    "$bin" run "$k" --out "$out/kinematic/$name" --quiet > "$out/kinematic-$name.log" 2>&1 || {
        echo "$name failed: $(tail -1 "$out/kinematic-$name.log")"; rm -f "$k"; exit 1; }
    rm -f "$k"
done
"$bin" run scenarios/fig7-neural-gas.toml --trials 1000 --out "$out/rapier/fig7-neural-gas-1000" \
    --quiet > "$out/rapier-fig7.log" 2>&1
echo "outputs in $out"
