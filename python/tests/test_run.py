"""visuomotor.run / resume / read_trials / read_eval against the CLI; ScenarioError."""

from __future__ import annotations

import _thread
import json
import pathlib
import threading
import time

import numpy as np
import pytest

import visuomotor
from conftest import FIG7, cli, kinematic_fig7



def summary_but_time(path: pathlib.Path) -> dict:
    s = json.loads(path.read_text())
    return {k: v for k, v in s.items() if k != "wall_time_s"}


def test_scenario_error_has_place_and_key():
    text = FIG7.read_text().replace("units = 300", "units = 0")
    with pytest.raises(visuomotor.ScenarioError) as e:
        visuomotor.Scenario.from_toml(text, "fig7.toml")
    assert e.value.path == "fig7.toml"
    assert e.value.key is not None and "units" in e.value.key
    line = text.splitlines().index("units = 0") + 1
    assert (e.value.line, e.value.column) == (line, 1)
    assert f"fig7.toml:{line}:1" in str(e.value)


def test_scenario_syntax_error_has_line_and_column(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('name = "x"\ntrials = "many"\n')
    with pytest.raises(visuomotor.ScenarioError) as e:
        visuomotor.Scenario.load(p)
    assert e.value.line == 2 and e.value.column is not None
    assert e.value.key is None
    assert isinstance(e.value, visuomotor.VisuomotorError)


def test_missing_scenario_file_is_a_scenario_error(tmp_path):
    with pytest.raises(visuomotor.ScenarioError) as e:
        visuomotor.Scenario.load(tmp_path / "nope.toml")
    assert e.value.line is None and "cannot read" in str(e.value)


def test_resolved_is_what_check_prints(small):
    scn = visuomotor.Scenario.load(small)
    printed = cli("check", str(small)).stdout
    assert scn.resolved().to_toml().strip() in printed
    assert scn.resolved().to_toml() == scn.to_toml()


def test_run_writes_the_cli_files_byte_for_byte(tmp_path, small):
    cli("run", str(small), "--out", str(tmp_path / "cli"), "--quiet")
    s = visuomotor.run(str(small), tmp_path / "py")
    for f in ["trials.csv", "learner_state.json", "eval.csv", "scenario.toml",
              "oracle/trials.csv"]:
        a, b = (tmp_path / "cli" / f).read_bytes(), (tmp_path / "py" / f).read_bytes()
        assert a == b, f
    assert summary_but_time(tmp_path / "cli" / "summary.json") == summary_but_time(
        tmp_path / "py" / "summary.json"
    )
    on_disk = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert s["final_error_mm"] == on_disk["final_error_mm"]
    assert s["trials_done"] == 250


def test_seed_and_trials_as_the_cli_options(tmp_path, small):
    cli("run", str(small), "--out", str(tmp_path / "cli"), "--seed", "7", "--trials", "120",
        "--quiet")
    visuomotor.run(visuomotor.Scenario.load(small), tmp_path / "py", seed=7, trials=120)
    for f in ["trials.csv", "learner_state.json", "eval.csv"]:
        assert (tmp_path / "cli" / f).read_bytes() == (tmp_path / "py" / f).read_bytes(), f


def test_read_trials_and_eval_by_column_name(tmp_path, small):
    visuomotor.run(small, tmp_path, oracle=False)
    t = visuomotor.read_trials(tmp_path)
    assert t["trial"].dtype == np.int64 and list(t["trial"][:3]) == [1, 2, 3]
    assert t["status"].dtype == object and "ok" in set(t["status"])
    assert t["coarse_mm"].dtype == np.float64 and len(t["coarse_mm"]) == 250
    failed = t["status"] != "ok"
    assert np.all(np.isnan(t["fine1_mm"][failed]) | ~failed[failed])
    e = visuomotor.read_eval(tmp_path)
    assert list(e["step"][:1]) == [0] and e["coarse_failed"].dtype == np.int64
    assert e["coarse_mean_mm"].dtype == np.float64


def test_read_trials_refuses_an_unknown_schema_version(tmp_path, small):
    visuomotor.run(small, tmp_path, trials=5, oracle=False)
    p = tmp_path / "trials.csv"
    lines = p.read_text().splitlines()
    lines[-1] = lines[-1][: lines[-1].rindex(",")] + ",99"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"trials.csv:6: schema_version '99'"):
        visuomotor.read_trials(tmp_path)


def test_ctrl_c_stops_after_the_trial_with_a_checkpoint_then_resume_finishes(tmp_path):
    scn = kinematic_fig7(tmp_path, 3000, evaluation=False)
    full = tmp_path / "full"
    visuomotor.run(scn, full, oracle=False)
    out = tmp_path / "stopped"
    # Ctrl-C once the run is under way (100 rows of trials.csv), not after a fixed time: the
    # 3000 kinematic trials can take less than half a second, and a timer of 0.5 s then fired
    # after the run had ended (no KeyboardInterrupt in the test, one at pytest's exit).
    done = threading.Event()

    def interrupt_when_under_way():
        csv = out / "trials.csv"
        while not done.is_set():
            if csv.exists() and csv.read_text().count("\n") > 100:
                _thread.interrupt_main()
                return
            time.sleep(0.001)

    watcher = threading.Thread(target=interrupt_when_under_way)
    watcher.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            visuomotor.run(scn, out, oracle=False)
    finally:
        done.set()
        watcher.join()
    cp = json.loads((out / "checkpoint.json").read_text())
    assert 0 < cp["trial"] < 3000 and not cp["finished"]
    rows = (out / "trials.csv").read_text().splitlines()
    assert len(rows) - 1 == cp["trial"]
    s = visuomotor.resume(out, oracle=False)
    assert s["trials_done"] == 3000 and s["resumed_from"] == cp["trial"]
    for f in ["trials.csv", "learner_state.json"]:
        assert (full / f).read_bytes() == (out / f).read_bytes(), f


def test_a_sweep_is_refused_with_a_clear_error(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(FIG7.read_text() + '\n[sweep]\nkey = "learner.units"\nvalues = [30, 50]\n')
    with pytest.raises(ValueError, match="is a sweep"):
        visuomotor.run(p, tmp_path / "out")
