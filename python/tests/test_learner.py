"""A learner written in Python through visuomotor.run(learner=...); the Python port of
examples/own_learner.rs against the Rust example."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import visuomotor
from conftest import ROOT, built, kinematic_fig7

sys.path.insert(0, str(ROOT / "python" / "examples"))
from nearest_table import NearestTable  # noqa: E402


class Still:
    """A learner that always commands the rest pose and learns nothing; `fail` makes one
    method misbehave."""

    name = "still"

    def __init__(self, fail=None):
        self.fail = fail
        self.learned = 0

    def recall(self, u):
        if self.fail == "recall":
            raise RuntimeError("no recall today")
        return ("recall", u.copy())

    def coarse(self, r):
        assert r[0] == "recall"
        if self.fail == "coarse_nan":
            return [np.nan, 0.7, -3.0]
        if self.fail == "coarse_shape":
            return [0.0, 0.7]
        return np.radians([0.0, 40.0, -170.0])

    def fine(self, r, theta_prev, v_prev):
        assert theta_prev.shape == (3,) and v_prev.shape == (4,)
        if self.fail == "fine":
            raise ZeroDivisionError("fine by zero")
        return theta_prev

    def learn(self, r, trial):
        assert trial.theta0.shape == (3,) and trial.v1.shape == (4,)
        if self.fail == "learn":
            raise KeyError("k")
        self.learned += 1
        return None

    def save_state(self):
        return {"learned": self.learned}

    def load_state(self, s):
        self.learned = s["learned"]


def statuses(out):
    t = visuomotor.read_trials(out)
    return t["status"], t["detail"]


@pytest.mark.parametrize(
    "fail, status, text",
    [
        ("recall", "coarse_output_invalid", "recall: RuntimeError: no recall today"),
        ("coarse_nan", "coarse_output_invalid", "coarse: returned element 0 is NaN"),
        ("coarse_shape", "coarse_output_invalid", "coarse: returned expected shape (3,)"),
        ("fine", "fine_output_invalid", "fine: ZeroDivisionError: fine by zero"),
        ("learn", "learn_failed", "learn: KeyError: 'k'"),
    ],
)
def test_a_misbehaving_method_fails_its_trial_with_the_method_named(tmp_path, fail, status, text):
    scn = kinematic_fig7(tmp_path, 5, evaluation=False)
    s = visuomotor.run(scn, tmp_path / "out", learner=Still(fail), oracle=False)
    st, detail = statuses(tmp_path / "out")
    assert list(st) == [status] * 5
    assert all(text in d for d in detail), detail[0]
    assert s["failed"] == {status: 5}


def test_a_python_learner_gets_the_files_and_its_state(tmp_path):
    scn = kinematic_fig7(tmp_path, 30)
    learner = Still()
    s = visuomotor.run(scn, tmp_path / "out", learner=learner, oracle=False)
    assert s["trials_done"] == 30 and learner.learned == s["learning_steps"] > 0
    out = tmp_path / "out"
    for f in ["trials.csv", "summary.json", "eval.csv", "checkpoint.json"]:
        assert (out / f).exists(), f
    state = json.loads((out / "policy_state.json").read_text())
    assert state["policy"] == "still" and state["state"] == {"learned": learner.learned}
    assert json.loads((out / "checkpoint.json").read_text())["policy"] == {
        "learned": learner.learned
    }
    # the frozen copy (deepcopy) learned nothing during the evaluations
    assert len(visuomotor.read_eval(out)["step"]) >= 2


def test_initial_units_are_the_learner_streams_draws(tmp_path):
    scn = visuomotor.Scenario.load(kinematic_fig7(tmp_path, 10))
    u = visuomotor.initial_units(scn)
    assert u["w"].shape == (300, 4) and u["theta"].shape == (300, 3) and u["a"].shape == (300, 3, 4)
    assert u["seed"] == visuomotor.stream_seed_of(scn.seed, "learner")
    again = visuomotor.initial_units(scn, n=2)
    np.testing.assert_array_equal(again["w"], u["w"][:2])


def nearest_table_matches_rust(tmp_path: pathlib.Path, trials: int) -> None:
    example = built("examples/own_learner")
    rust = tmp_path / "rust"
    subprocess.run(
        [str(example), "scenarios/fig7-neural-gas.toml", "--trials", str(trials), "--out", str(rust)],
        cwd=ROOT, check=True, capture_output=True,
    )
    scn = visuomotor.Scenario.load(ROOT / "scenarios/fig7-neural-gas.toml").replace(
        rig="kinematic", trials=trials
    )
    py = tmp_path / "py"
    visuomotor.run(scn, py, learner=NearestTable(scn), oracle=False)
    a = (rust / "nearest_table" / "trials.csv").read_bytes()
    b = (py / "trials.csv").read_bytes()
    if a != b:
        for i, (x, y) in enumerate(zip(a.splitlines(), b.splitlines())):
            assert x == y, f"line {i + 1} differs"
    assert a == b
    assert (rust / "nearest_table" / "eval.csv").read_bytes() == (py / "eval.csv").read_bytes()


def test_the_python_nearest_table_gives_the_rust_examples_trials_bit_for_bit(tmp_path):
    nearest_table_matches_rust(tmp_path, 4000)
