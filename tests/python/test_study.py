"""Studies from Python: run_study gives the CLI's trials and metrics, and Study reads a store
read-only with the same rows that SQLite itself holds."""

import hashlib
import json
import math
import pathlib
import sqlite3

import numpy as np
import pytest

import armrehab

TINY = """study: py_tiny
description: a tiny interaction check for the Python tests
seed: 3
subjects: [{name: A, body_mass: 70, height: 1.7}]
conditions: [emu_transparent, able_joint_impedance]
trials: 2
trial_duration: 0.5
"""


@pytest.fixture(scope="module")
def stores(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("study")
    config = d / "tiny.yaml"
    config.write_text(TINY)
    cli_out = cli("study", "interaction", "--config", config, "--db", d / "cli.db", "--quiet",
                  "--json", d / "cli.json")
    py_out = armrehab.run_study("interaction", config=config, db=d / "py.db", workers=2,
                                progress=False)
    return d, json.loads((d / "cli.json").read_text()), py_out


def test_run_study_equals_cli(stores):
    d, cli_out, py_out = stores
    assert py_out["study"] == "py_tiny"
    assert py_out["trials_total"] == cli_out["run"]["trials_total"] == 4
    assert py_out["trials_done"] == cli_out["run"]["trials_done"] == 4
    assert not py_out["interrupted"] and not py_out["errors"]
    assert [c["id"] for c in py_out["claims"]] == [c["id"] for c in cli_out["claims"]]
    assert [c["value"] for c in py_out["claims"]] == [c["value"] for c in cli_out["claims"]]
    a = armrehab.Study(d / "cli.db").trials().sort_values(["session_id", "idx"])
    b = armrehab.Study(d / "py.db").trials().sort_values(["session_id", "idx"])
    assert len(a) == len(b) == 4
    metric_columns = [c for c in a.columns if c not in ("id", "session_id", "phase", "condition",
                                                        "idx", "t_start", "t_end", "status")]
    assert metric_columns and metric_columns == [c for c in b.columns if c in metric_columns]
    np.testing.assert_array_equal(a[metric_columns].to_numpy(), b[metric_columns].to_numpy())


def test_run_study_over_canopen_equals_cli_and_keeps_its_hardware(stores, cli):
    d, _, _ = stores
    cli("study", "interaction", "--config", d / "tiny.yaml", "--db", d / "cli_can.db", "--quiet",
        "--hardware", "canopen", "--bus", "sim")
    py = armrehab.run_study("interaction", config=d / "tiny.yaml", db=d / "py_can.db", workers=2,
                            progress=False, hardware="canopen", bus="sim")
    assert py["trials_done"] == 4 and not py["errors"]

    def metrics(path):
        t = armrehab.Study(path).trials().sort_values(["session_id", "idx"])
        cols = [c for c in t.columns if c not in ("id", "session_id", "phase", "condition", "idx",
                                                  "t_start", "t_end", "status")]
        return t[cols].to_numpy()

    # The same trials as the command line over the bus, bit for bit, and not those of SimHardware:
    # the drives see the joints one SYNC late and quantise the torque.
    np.testing.assert_array_equal(metrics(d / "py_can.db"), metrics(d / "cli_can.db"))
    assert not np.array_equal(metrics(d / "py_can.db"), metrics(d / "py.db"))
    s = armrehab.Study(d / "py_can.db")
    assert s.meta("hardware") == armrehab.Study(d / "cli_can.db").meta("hardware") == "canopen, bus sim"
    assert float(s.meta("wall_time_s")) > 0
    # The store is resumed only on the hardware it was run on, in one line that says so.
    with pytest.raises(Exception, match="holds sessions run on hardware canopen, bus sim; this run is on sim"):
        armrehab.run_study("interaction", config=d / "tiny.yaml", db=d / "py_can.db", progress=False)
    with pytest.raises(Exception, match="hardware"):
        armrehab.run_study("interaction", config=d / "tiny.yaml", db=d / "bad_hw.db", progress=False,
                           hardware="ethercat")


# The tiny workspace-load study, shared with tests/e2e/patients_test.sh.
WORKSPACE_TINY = (pathlib.Path(__file__).resolve().parent.parent / "support" / "workspace_load_tiny.yaml").read_text()


def _trial_metrics(path):
    t = armrehab.Study(path).trials().sort_values(["session_id", "idx"])
    cols = [c for c in t.columns if c not in ("id", "session_id", "phase", "condition", "idx",
                                              "t_start", "t_end", "status")]
    return t[cols].to_numpy()


@pytest.mark.parametrize("name,cli_name,cli_args,py_args", [
    ("force_field", "force-field", ["--subjects", "1", "--trials-scale", "0.02"],
     {"subjects": 1, "trials_scale": 0.02}),
    ("workspace_load", "workspace-load", ["--config", "{ws}"], {"config": "{ws}"}),
])
def test_run_study_runs_every_study_as_the_cli(tmp_path, cli, name, cli_name, cli_args, py_args):
    ws = tmp_path / "ws.yaml"
    ws.write_text(WORKSPACE_TINY)
    cli_args = [a.format(ws=ws) for a in cli_args]
    py_args = {k: (v.format(ws=ws) if isinstance(v, str) else v) for k, v in py_args.items()}
    cli("study", cli_name, *cli_args, "--db", tmp_path / "cli.db", "--quiet", "--json", tmp_path / "cli.json")
    py = armrehab.run_study(name, db=tmp_path / "py.db", workers=2, progress=False, **py_args)
    ref = json.loads((tmp_path / "cli.json").read_text())
    assert py["trials_done"] == ref["run"]["trials_done"] > 0 and not py["errors"]
    assert [(c["id"], c["value"], c["holds"]) for c in py["claims"]] == \
        [(c["id"], c["value"], c["holds"]) for c in ref["claims"]]
    np.testing.assert_array_equal(_trial_metrics(tmp_path / "py.db"), _trial_metrics(tmp_path / "cli.db"))
    assert name in armrehab._armrehab._study_names()


def test_run_study_refuses_a_trials_scale_outside_its_range(tmp_path):
    with pytest.raises(ValueError, match=r"trials_scale: 1.5.* is outside \(0, 1\]"):
        armrehab.run_study("force_field", db=tmp_path / "x.db", progress=False, trials_scale=1.5)


def test_rerun_resumes_without_new_trials(stores):
    d, _, _ = stores
    again = armrehab.run_study("interaction", config=d / "tiny.yaml", db=d / "py.db", progress=False)
    assert again["trials_done"] == 0 and again["trials_skipped"] == 4


def test_study_tables_equal_sqlite(stores):
    d, _, _ = stores
    path = d / "cli.db"
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    s = armrehab.Study(path)
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)

    subjects = s.subjects()
    assert list(subjects.columns) == ["id", "name", "body_mass", "height", "parameters_json"]
    assert subjects["name"].tolist() == [r[0] for r in con.execute("SELECT name FROM subjects ORDER BY id")]

    sessions = s.sessions()
    cols = [r[1] for r in con.execute("PRAGMA table_info(sessions)")]
    assert list(sessions.columns) == cols
    assert sessions["job_key"].tolist() == [r[0] for r in con.execute("SELECT job_key FROM sessions ORDER BY id")]

    trials = s.trials()
    rows = con.execute("SELECT id, idx, status, metrics_json FROM trials").fetchall()
    assert len(trials) == len(rows)
    for tid, idx, status, metrics_json in rows:
        row = trials[trials["id"] == tid].iloc[0]
        assert row["idx"] == idx and row["status"] == status
        for k, v in json.loads(metrics_json).items():
            v = float(v)
            assert (math.isnan(v) and math.isnan(row[k])) or row[k] == v, k

    claims = s.claims()
    assert claims["id"].tolist() == [r[0] for r in con.execute("SELECT id FROM claims")]
    events = s.events()
    assert len(events) == con.execute("SELECT count(*) FROM events").fetchone()[0]
    assert s.meta("study") == "py_tiny"
    con.close()
    del s
    # Reading wrote nothing.
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before


def test_signals_are_the_stored_float64_without_a_copy(stores):
    d, _, _ = stores
    path = d / "py.db"
    s = armrehab.Study(path)
    tid = int(s.trials()["id"].iloc[0])
    signals = s.signals(tid)
    info = s.signal_info(tid)
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    rows = con.execute("SELECT channel, unit, rate_hz, n, data FROM signals WHERE trial_id = ? "
                       "ORDER BY id", (tid,)).fetchall()
    assert list(signals) == [r[0] for r in rows] == info["channel"].tolist()
    for channel, unit, rate, n, blob in rows:
        x = signals[channel]
        assert x.dtype == np.float64 and x.shape == (n,)
        assert not x.flags.owndata  # a view on the vector the store filled
        np.testing.assert_array_equal(x, np.frombuffer(blob, dtype="<f8"))
        row = info[info["channel"] == channel].iloc[0]
        assert row["unit"] == unit and row["rate_hz"] == rate and row["n"] == n
    # The arrays outlive the Study.
    del s
    assert np.isfinite(signals[rows[0][0]]).all()


def test_study_errors(tmp_path, stores):
    with pytest.raises(FileNotFoundError):
        armrehab.Study(tmp_path / "missing.db")
    (tmp_path / "other.db").write_bytes(b"not a database, just bytes" * 100)
    with pytest.raises(RuntimeError, match="other.db"):
        armrehab.Study(tmp_path / "other.db")
    d, _, _ = stores
    with pytest.raises(ValueError, match="trial_id: no trial 999999"):
        armrehab.Study(d / "py.db").signals(999999)
    with pytest.raises(ValueError, match="'nope' is not interaction"):
        armrehab.run_study("nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY.replace("trials: 2", "trials: -1"))
    with pytest.raises(ValueError, match="trials"):
        armrehab.run_study("interaction", config=bad, db=tmp_path / "bad.db", progress=False)
