"""Benchmarks of the Python front (a script, not a timed test): ``env.step`` of
``visuomotor/Reach-v0`` on the kinematic and the rapier rig, a whole trial driven from Python
through ``visuomotor.Rig`` against the same trials in the CLI, and the per-trial cost of a
learner written in Python (the nearest table of nearest_table.py) against the Rust example.

    python python/examples/bench.py [--steps N] [--trials N]

Run from the repository root after ``cargo build --release --examples`` (the CLI and the Rust
example are timed as binaries).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import gymnasium
import numpy as np

import visuomotor

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "examples"))
from nearest_table import NearestTable  # noqa: E402


def scenario(rig: str, trials: int, tmp: pathlib.Path) -> pathlib.Path:
    """Fig. 7 on `rig` with `trials` trials, no oracle, no evaluation."""
    text = (ROOT / "scenarios/fig7-neural-gas.toml").read_text()
    text = text.replace('rig = "rapier"', f'rig = "{rig}"').replace("oracle = true", "oracle = false")
    text = text.replace("trials = 4000", f"trials = {trials}")
    text = text[: text.index("[evaluation]")]
    p = tmp / f"{rig}.toml"
    p.write_text(text)
    return p


def bench_step(path: pathlib.Path, steps: int) -> float:
    env = gymnasium.make("visuomotor/Reach-v0", scenario=str(path)).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, (steps, 3))
    t = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return (time.perf_counter() - t) / steps


def python_trials(path: pathlib.Path, trials: int) -> float:
    """Trials driven from Python: set-target, the coarse move and five fine moves of a fixed
    linear map (the rest pose plus a small correction), the looks in between."""
    rig = visuomotor.Rig(path, seed=1)
    rest = np.radians([0.0, 40.0, -170.0])
    a = np.zeros((3, 4))
    a[0, 0] = -1e-3
    t = time.perf_counter()
    for k in range(1, trials + 1):
        rig.apply_events(k)
        try:
            u = rig.set_target()
        except visuomotor.TargetNotSeen:
            continue
        theta = rest
        for _ in range(6):
            try:
                v, theta = rig.move(theta)
            except visuomotor.MotionRefused:
                break
            if v is None:
                break
            theta = theta + a @ (u - v)
    return (time.perf_counter() - t) / trials


def cli_trials(path: pathlib.Path, trials: int, tmp: pathlib.Path) -> float:
    out = tmp / ("cli-" + path.stem)
    subprocess.run([str(ROOT / "target/release/visuomotor"), "run", str(path), "--out", str(out),
                    "--quiet"], check=True, capture_output=True)
    return json.loads((out / "summary.json").read_text())["wall_time_s"] / trials


def learner_trials(trials: int, tmp: pathlib.Path) -> tuple:
    scn = visuomotor.Scenario.load(scenario("kinematic", trials, tmp))
    py = visuomotor.run(scn, tmp / "nt-py", learner=NearestTable(scn), oracle=False)
    subprocess.run([str(ROOT / "target/release/examples/own_learner"), str(tmp / "kinematic.toml"),
                    "--out", str(tmp / "nt-rust")], check=True, capture_output=True, cwd=ROOT)
    rust = json.loads((tmp / "nt-rust/nearest_table/summary.json").read_text())
    return py["wall_time_s"] / trials, rust["wall_time_s"] / trials


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--trials", type=int, default=500)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        rows = []
        for rig in ("kinematic", "rapier"):
            path = scenario(rig, a.trials, tmp)
            steps = a.steps if rig == "kinematic" else max(a.steps // 10, 50)
            trials = a.trials if rig == "kinematic" else max(a.trials // 5, 20)
            path_t = scenario(rig, trials, tmp)
            rows.append((f"env.step, {rig}", bench_step(path, steps), steps))
            rows.append((f"Python-driven trial, {rig}", python_trials(path_t, trials), trials))
            rows.append((f"CLI trial, {rig} (neural gas)", cli_trials(path_t, trials, tmp), trials))
        py, rust = learner_trials(a.trials, tmp)
        rows.append(("nearest table in Python, trial (kinematic)", py, a.trials))
        rows.append(("nearest table in Rust, trial (kinematic)", rust, a.trials))
    for name, s, n in rows:
        print(f"{name:<45} {s * 1e3:9.3f} ms  (n = {n})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
