"""The run file: bit-identical round trip, atomic writes, refusal of partial/foreign/corrupt/newer files, tables."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import h5py
import numpy as np
import pytest

import pastil.io.writer
from pastil import config as cfgmod
from pastil.dataset import (
    SCHEMA_VERSION,
    check_one_configuration,
    costs_table,
    open_run,
    read_evaluations,
    read_final,
    read_round,
    read_run,
    read_study,
    read_task,
    read_time,
    rounds_table,
    summary,
    write_run,
)
from pastil.errors import DataFileError, OutputExistsError
from pastil.io.provenance import atomic_h5, stamp
from pastil.learning import Update
from pastil.records import ExecutionRecord, RoundRecord, RunRecord
from pastil.tasks import PushConfig, PushTask
from pastil.tasks.base import named_weights

SCHEMA_1 = Path(__file__).parent / "data" / "schema1_lift_ha-pastil.h5"  # kept as written by a pastil of schema 1

SEGMENTS = ("none", "consistent", "inconsistent", "first")


def _min_jerk(s):
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def _execution(t, rng, lag_s, mass_kg):
    """A smooth pose along 1/8 of a circle of radius 0.7 m, lagging behind the reference by a first-order filter."""
    theta = -0.4 + 0.8 * _min_jerk(np.clip(t / 4.0, 0, 1))
    ref = np.column_stack([0.7 * np.cos(theta), 0.7 * np.sin(theta), np.full_like(t, 0.5),
                           np.full_like(t, np.pi), 0.01 * np.sin(t), np.zeros_like(t)])
    alpha = 0.01 / (lag_s + 0.01)
    out = ref.copy()
    for k in range(1, t.size):
        out[k] = out[k - 1] + alpha * (ref[k] - out[k - 1])
    out[:, 2] -= 0.002 * mass_kg * (t > 1.6)
    return ref, out + 1e-5 * rng.standard_normal(out.shape)


def _joints(t, phase):
    """Joint positions (T, 9) near a Panda posture: the arm swinging slowly, the fingers held at 2 cm."""
    arm = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]) + 0.1 * np.sin(0.5 * t[:, None] + phase + np.arange(7))
    return np.column_stack([arm, np.full((t.size, 2), 0.02)])


def synthetic_run(n_rounds=3, n_samples=520, n_features=25, final=True, seed=0) -> RunRecord:
    """A run record with arrays shaped and smooth like a simulated Push run (not random noise)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_samples) / 100.0
    centres = np.linspace(0, t[-1], n_features)
    phi = np.exp(-0.5 * ((t[:, None] - centres) / 0.15) ** 2)
    phi /= phi.sum(axis=1, keepdims=True)
    w_k = np.full((n_features, 3), 50.0)
    w_p = rng.normal(0, 0.01, (n_features, 6))
    w_k0, w_p0 = w_k.copy(), w_p.copy()
    correcting = (t > 1.0) & (t < 3.5)
    rounds = []
    for i in range(n_rounds):
        mass = float(rng.uniform(2, 3))
        xi_ref, xi_nc = _execution(t, rng, 0.08, mass)
        _, xi_corr = _execution(t, rng, 0.05, mass)
        xi_corr[:, 1] += 0.03 * np.sin(np.pi * np.clip((t - 1.0) / 2.5, 0, 1)) * correcting
        force = np.zeros((n_samples, 3))
        force[:, 1] = np.clip(400 * (xi_corr[:, 1] - xi_nc[:, 1]), -148.5, 148.5) * correcting
        err = (xi_corr - xi_nc) * correcting[:, None]
        segment = np.where(correcting[:, None], 1 + (np.abs(err) > 0.01), 0).astype(np.int8)
        prev = np.zeros_like(segment) if i == 0 else rounds[-1].update.segment
        dK = np.where(segment == 1, 20.0, np.where(segment == 2, -30.0, 0.0)) * np.abs(err) * 100
        dP = 0.5 * err
        dw_k = np.linalg.lstsq(phi, dK[:, :3], rcond=None)[0]
        dw_p = np.linalg.lstsq(phi, dP, rcond=None)[0]
        w_k, w_p = w_k + dw_k, w_p + dw_p
        box = xi_nc[:, :3] + [0, 0.1, 0]
        shared = {"reference": xi_ref, "stiffness": phi @ w_k, "draws": {"mass_kg": mass}}
        nc = ExecutionRecord(
            pose=xi_nc, q=_joints(t, i), bodies={"box": box}, limits=np.array([0.4 + 0.1 * i, 0.7]),
            cost={"total": 1.0 / (i + 1), "c_y": 0.5 / (i + 1), "c_t": 0.3 / (i + 1), "c_s": 0.2 / (i + 1)},
            events=(("contact_begin", 0.8 + 0.01 * i), ("mass_change", 2.1), ("contact_end", 3.9)), **shared)
        corr = ExecutionRecord(pose=xi_corr, teacher_force_n=force, q=_joints(t, i + 0.5),
                               bodies={"box": xi_corr[:, :3] + [0, 0.1, 0]}, limits=np.array([0.9, 1.0]), **shared)
        update = Update(dK=dK, dP=dP, segment=segment, prev_segment=prev, dw_k=dw_k, dw_p=dw_p)
        rounds.append(RoundRecord(index=i, nc=nc, corr=corr, update=update, w_k=w_k, w_p=w_p))
    fin = None
    evaluations = {}
    if final:
        _, xi = _execution(t, rng, 0.08, 2.5)
        fin = ExecutionRecord(pose=xi, stiffness=phi @ w_k, reference=xi + 0.01, q=_joints(t, 7.0),
                              bodies={"box": xi[:, :3]}, limits=np.array([0.5, 0.8]),
                              cost={"total": 0.2, "c_y": 0.1, "c_t": 0.05, "c_s": 0.05},
                              events=(("contact_begin", 0.79),), draws={"mass_kg": 2.5})
        evaluations = {"constant_50": ExecutionRecord(pose=xi, stiffness=np.full((n_samples, 3), 50.0),
                                                      cost={"total": 0.4, "c_y": 0.3}, events=(), q=_joints(t, 8.0))}
    config = {"rounds": n_rounds, "learner": {"alpha": 2.5, "offsets": [0.01, 0.02]}, "task": {"name": "push"}}
    return RunRecord(task="push", learner="ha-pastil", variant="default", seed=seed, config=config, t_s=t,
                     features=phi, rounds=tuple(rounds), final=fin,
                     learner_state={"prev_segment": rounds[-1].update.segment if rounds else np.zeros((n_samples, 6),
                                                                                               np.int8),
                                    "n_updates": np.int64(n_rounds)},
                     segment_names=SEGMENTS, w_k0=w_k0, w_p0=w_p0, evaluations=evaluations)


def assert_identical(a, b, where="record"):
    """Every array and value of two records, bit for bit."""
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            assert_identical(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            assert_identical(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_identical(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), where
    else:
        assert a == b, where


def test_round_trip_is_bit_identical(tmp_path):
    run = synthetic_run()
    back = read_run(write_run(tmp_path / "run.h5", run))
    assert (back.task, back.learner, back.variant, back.seed) == ("push", "ha-pastil", "default", 0)
    assert back.config == run.config and back.segment_names == SEGMENTS
    assert len(back.rounds) == 3 and list(back.evaluations) == ["constant_50"]
    assert_identical(back, run)  # every field of every record, the executions' and the updates', bit for bit


def test_the_records_lie_in_the_file_under_today_s_names(tmp_path):
    run = synthetic_run()
    with h5py.File(write_run(tmp_path / "run.h5", run), "r") as f:
        g, r = f["round_001"], run.rounds[1]
        for ds, value in (("xi_ref", r.nc.reference), ("xi_nc", r.nc.pose), ("xi_corr", r.corr.pose),
                          ("stiffness", r.nc.stiffness), ("dK", r.update.dK), ("dw_p", r.update.dw_p),
                          ("oracle_force", r.corr.teacher_force_n), ("q_nc", r.nc.q), ("q_corr", r.corr.q),
                          ("extras/box_xyz_nc", r.nc.bodies["box"]), ("extras/limits_corr", r.corr.limits)):
            assert np.array_equal(g[ds][()], value), ds
        assert list(g["extras"]) == ["box_xyz_nc", "limits_nc", "box_xyz_corr", "limits_corr"]
        assert list(f["final/extras"]) == ["box_xyz", "limits", "xi_ref"]
        assert np.array_equal(f["final/extras/xi_ref"][()], run.final.reference)
        assert list(f["evaluations/constant_50/extras"]) == []  # no reference, bodies or limits given


def test_run_without_final_or_rounds_round_trips(tmp_path):
    back = read_run(write_run(tmp_path / "r.h5", synthetic_run(n_rounds=0, final=False)))
    assert back.rounds == () and back.final is None and back.evaluations == {}


def test_layout_is_readable_with_plain_h5py(tmp_path):
    run = synthetic_run()
    with h5py.File(write_run(tmp_path / "run.h5", run), "r") as f:
        assert f.attrs["complete"] and f.attrs["kind"] == "run" and f.attrs["schema_version"] == SCHEMA_VERSION
        assert (f.attrs["task"], f.attrs["learner"], f.attrs["variant"], f.attrs["seed"]) == (
            "push", "ha-pastil", "default", 0)
        assert json.loads(f.attrs["config"]) == run.config
        assert f["t"].shape == (520,) and f["features"].shape == (520, 25)
        g = f["round_001"]
        assert g["xi_nc"].compression == "gzip" and g["xi_nc"].shuffle
        assert np.array_equal(g["oracle_force"][()], run.rounds[1].corr.teacher_force_n)
        assert g["q_corr"].shape == (520, 9) and g["q_corr"].attrs["units"] == "rad, rad, rad, rad, rad, rad, rad, m, m"
        assert f["final/q"].shape == f["evaluations/constant_50/q"].shape == (520, 9)
        assert g["segment"].dtype == np.int8
        assert list(g["segment"].attrs["code_names"]) == list(SEGMENTS)
        assert g.attrs["cost"] == run.rounds[1].nc.cost["total"] and g.attrs["cost_c_y"] == run.rounds[1].nc.cost["c_y"]
        assert list(g["events/name"].asstr()[()]) == ["contact_begin", "mass_change", "contact_end"]
        assert g["events/time_s"][1] == 2.1 and g["draws"].attrs["mass_kg"] == run.rounds[1].nc.draws["mass_kg"]
        assert f["final"].attrs["cost"] == 0.2 and f["evaluations/constant_50"].attrs["cost_c_y"] == 0.3


def test_interrupted_write_leaves_no_file_and_its_unfinished_image_reads_as_partial(tmp_path, monkeypatch):
    path = tmp_path / "out" / "run.h5"
    unfinished = tmp_path / "unfinished.h5"

    def interrupt(group, record):
        # the file as it stands in memory at this moment: rounds written, not complete
        group.file.flush()
        unfinished.write_bytes(group.file.id.get_file_image())
        raise KeyboardInterrupt

    monkeypatch.setattr(pastil.io.writer, "_final", interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_run(path, synthetic_run())
    assert not path.parent.exists()  # nothing reached the disk
    with pytest.raises(DataFileError, match="partial file"):
        read_run(unfinished)


def test_existing_output_refused_and_untouched_without_force(tmp_path, monkeypatch):
    path = write_run(tmp_path / "run.h5", synthetic_run(seed=0))
    before = path.read_bytes()
    monkeypatch.setenv("PASTIL_RESCUE_DIR", str(tmp_path / "rescue"))
    with pytest.raises(OutputExistsError, match="exists; pass --force to overwrite it; the run is kept in ") as refused:
        write_run(path, synthetic_run(seed=1))
    assert path.read_bytes() == before
    # the record refused, maybe one another process's file got ahead of, is kept
    assert read_run(str(refused.value).rpartition("the run is kept in ")[2]).seed == 1
    write_run(path, synthetic_run(seed=1), force=True)
    assert read_run(path).seed == 1


def _stamped(path, *, kind="run", schema_version=SCHEMA_VERSION, complete=True):
    with h5py.File(path, "w") as f:
        stamp(f, kind=kind, schema_version=schema_version, config={})
        f.attrs["complete"] = complete
    return path


def test_each_bad_file_refused_with_its_own_message(tmp_path):
    good = write_run(tmp_path / "good.h5", synthetic_run())
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    cases = {
        _stamped(tmp_path / "partial.h5", complete=False): r"partial file",
        foreign: r"not a pastil file",
        truncated: r"not a readable HDF5 file",
        _stamped(tmp_path / "newer.h5", schema_version=SCHEMA_VERSION + 1):
            rf"schema version {SCHEMA_VERSION + 1}, this pastil reads versions 1\.\.{SCHEMA_VERSION}",
        _stamped(tmp_path / "study.h5", kind="study"): r"a pastil 'study' file, expected a 'run' file",
        tmp_path / "missing.h5": r"no such file",
    }
    for path, message in cases.items():
        for reader in (open_run, read_run, costs_table, summary):
            with pytest.raises(DataFileError, match=message):
                reader(path)


def test_run_file_missing_a_dataset_is_reported_damaged(tmp_path):
    path = write_run(tmp_path / "run.h5", synthetic_run())
    with h5py.File(path, "a") as f:
        del f["round_001/xi_nc"]
    with pytest.raises(DataFileError, match=r"damaged run file.*xi_nc"):
        read_run(path)


def as_schema_2(path):
    """Turn a run file into what a pastil of schema 2 wrote: no joint positions; returns ``path``."""
    with h5py.File(path, "a") as f:
        f.attrs["schema_version"] = 2
        for group in [f[k] for k in f if k.startswith("round_")] + [f["final"], *f.get("evaluations", {}).values()]:
            for name in ("q_nc", "q_corr", "q"):
                if name in group:
                    del group[name]
    return path


def test_a_file_of_schema_2_reads_with_no_joint_positions_and_everything_else(tmp_path):
    run = synthetic_run(n_rounds=2)
    back = read_run(as_schema_2(write_run(tmp_path / "run.h5", run)))
    assert [(r.nc.q, r.corr.q) for r in back.rounds] == [(None, None)] * 2
    assert back.final.q is None and back.evaluations["constant_50"].q is None
    r = run.rounds[1]
    assert_identical(back.rounds[1], dataclasses.replace(r, nc=dataclasses.replace(r.nc, q=None),
                                                         corr=dataclasses.replace(r.corr, q=None)))
    assert "schema 2" in summary(tmp_path / "run.h5")


def test_a_file_of_schema_1_reads_into_today_s_records():
    run = read_run(SCHEMA_1)
    with h5py.File(SCHEMA_1, "r") as f:
        assert f.attrs["schema_version"] == 1
        rnd, g = run.rounds[0], f["round_000"]
        assert np.array_equal(rnd.nc.reference, g["xi_ref"][()])
        assert np.array_equal(rnd.corr.reference, rnd.nc.reference)
        assert np.array_equal(rnd.corr.teacher_force_n, g["oracle_force"][()]) and rnd.nc.teacher_force_n is None
        assert np.array_equal(rnd.corr.bodies["box"], g["extras/box_xyz_corr"][()])
        assert np.array_equal(rnd.nc.limits, g["extras/limits_nc"][()]) and rnd.nc.q is None
        assert rnd.nc.cost["total"] == g.attrs["cost"] and rnd.corr.cost is None
        assert np.array_equal(rnd.update.segment, g["segment"][()]) and rnd.update.segment.dtype == np.int8
        assert np.array_equal(run.final.reference, f["final/extras/xi_ref"][()])
        assert set(run.final.bodies) == {"box"} and run.final.q is None


def test_costs_table_equals_the_attributes(tmp_path):
    paths = [write_run(tmp_path / f"s{s}.h5", synthetic_run(seed=s)) for s in (0, 1)]
    df = costs_table(paths)
    assert list(df.columns) == ["file", "task", "learner", "variant", "seed", "round", "label", "component", "value"]
    # 3 rounds x 4 components + final 4 + constant_50 2, per file
    assert len(df) == 2 * (3 * 4 + 4 + 2)
    with h5py.File(paths[1], "r") as f:
        for label in ("round_000", "round_002", "final", "evaluations/constant_50"):
            rows = df[(df.seed == 1) & (df.label == label)].set_index("component").value
            attrs = f[label].attrs
            assert rows["total"] == attrs["cost"]
            assert {k: rows[k] for k in rows.index if k != "total"} == {
                k[5:]: v for k, v in attrs.items() if k.startswith("cost_")}
    assert set(df[df.label == "final"]["round"]) == {3}
    totals = rounds_table(paths)
    assert list(totals.columns) == ["file", "task", "learner", "variant", "seed", "round", "label", "cost"]
    assert len(totals) == 2 * 5
    expected = df[df.component == "total"].value.to_numpy()
    assert np.array_equal(totals.cost.to_numpy(), expected)
    assert totals.seed.dtype == np.int64 and totals["round"].dtype == np.int64


def test_summary_names_run_rounds_final_cost_and_events(tmp_path):
    path = write_run(tmp_path / "run.h5", synthetic_run())
    text = summary(path)
    assert "push / ha-pastil / default, seed 0" in text
    assert "520 per execution at 100 Hz, 25 features" in text
    assert "rounds       3; cost of xi_nc per round: 1 0.5 0.3333" in text
    assert "final        cost 0.2 (c_y 0.1, c_t 0.05, c_s 0.05)" in text
    assert "contact_begin at 0.79 s" in text and "constant_50" in text


def test_size_of_a_15_round_run_at_520_samples(tmp_path):
    path = write_run(tmp_path / "run.h5", synthetic_run(n_rounds=15))
    size_mb = path.stat().st_size / 1e6
    print(f"15-round T=520 run file: {size_mb:.2f} MB")
    assert size_mb < 3.0


@pytest.mark.parametrize("part, change, message", [
    ("corr", dict(pose=np.zeros((519, 6)), reference=None, stiffness=np.zeros((519, 3)), teacher_force_n=None,
                  q=None, bodies={}), r"corr has 519 samples, nc has 520"),
    ("nc", dict(cost={"c_y": 1.0}), r"cost must contain 'total'"),
    ("nc", dict(cost=None), r"nc must have its cost"),
    ("update", dict(segment=np.full((520, 6), 1.5)), r"segment must hold integer codes"),
    ("update", dict(dK=np.zeros((520, 3))), r"dK must have shape \(520, 6\), got \(520, 3\)"),
    ("", dict(w_k=np.zeros((3, 3))), r"w_k must have shape \(25, 3\), got \(3, 3\)"),
    ("nc", dict(bodies={"a/b": np.zeros((520, 3))}), r"body name must be non-empty without '/'"),
    ("corr", dict(q=np.zeros((520, 7))), r"q must have shape \(520, 9\), got \(520, 7\)"),
    ("nc", dict(limits=np.zeros(3)), r"limits must have shape \(2\), got \(3,\)"),
])
def test_round_record_refuses_bad_shapes_and_names(part, change, message):
    rnd = synthetic_run(n_rounds=1, final=False).rounds[0]
    with pytest.raises(ValueError, match=message):
        if part:
            fields = {k: getattr(getattr(rnd, part), k) for k in getattr(rnd, part).__dataclass_fields__}
            built = type(getattr(rnd, part))(**(fields | change))
            dataclasses.replace(rnd, **{part: built})
        else:
            dataclasses.replace(rnd, **change)


def test_run_record_refuses_nan_in_config_and_unnamed_codes():
    run = synthetic_run(n_rounds=1)
    fields = {k: getattr(run, k) for k in run.__dataclass_fields__}
    with pytest.raises(ValueError, match="config must be JSON-able with finite numbers"):
        RunRecord(**{**fields, "config": {"alpha": float("nan")}})
    with pytest.raises(ValueError, match=r"segment_names must be str names indexed by code, got \(0, 1, 2, 3\)"):
        RunRecord(**{**fields, "segment_names": (0, 1, 2, 3)})
    with pytest.raises(ValueError, match="uses code 2, segment_names has 2"):
        RunRecord(**{**fields, "segment_names": ("none", "consistent")})


def test_costs_table_reads_a_changed_file_again(tmp_path):
    # the table caches each file's rows; a file edited in place (or replaced) must not be served from that cache
    path = write_run(tmp_path / "run.h5", synthetic_run())
    before = costs_table([path]).set_index(["label", "component"]).value
    with h5py.File(path, "a") as f:
        f["final"].attrs["cost"] = before["final", "total"] + 1.0
    after = costs_table([path]).set_index(["label", "component"]).value
    assert after["final", "total"] == before["final", "total"] + 1.0
    write_run(path, synthetic_run(seed=7), force=True)
    assert set(costs_table([path]).seed) == {7}


def test_partial_readers_give_what_read_run_gives(tmp_path):
    path = write_run(tmp_path / "run.h5", synthetic_run())
    whole = read_run(path)
    t = read_time(path)
    assert t.dtype == whole.t_s.dtype and t.tobytes() == whole.t_s.tobytes()
    for i in (0, 2):
        assert_identical(read_round(path, i), whole.rounds[i])
    final = read_final(path)
    assert_identical(final, whole.final)
    assert final.events == (("contact_begin", 0.79),)
    evaluations = read_evaluations(path)
    assert list(evaluations) == ["constant_50"]
    assert_identical(evaluations["constant_50"], whole.evaluations["constant_50"])


def test_partial_readers_refuse_what_the_run_lacks(tmp_path):
    path = write_run(tmp_path / "run.h5", synthetic_run(n_rounds=2, final=False))
    with pytest.raises(IndexError, match="no round 2 in a run of 2 rounds"):
        read_round(path, 2)
    with pytest.raises(DataFileError, match="the run has no final execution"):
        read_final(path)
    assert read_evaluations(path) == {}


def test_read_task_builds_the_task_as_it_ran(tmp_path):
    config = PushConfig(cube_mass_kg=2.0, cost_weights=(3.0, 1.0, 0.5))
    run = dataclasses.replace(synthetic_run(n_rounds=1), config={"task": cfgmod.to_dict(config)})
    task = read_task(write_run(tmp_path / "run.h5", run))
    assert isinstance(task, PushTask) and task.config == config
    assert named_weights(task) == {"c_y": 3.0, "c_t": 1.0, "c_s": 0.5}


def test_read_study_returns_flat_arrays_and_one_level_of_groups(tmp_path):
    path = tmp_path / "study.h5"
    with atomic_h5(path) as f:
        stamp(f, kind="study", schema_version=1, config={"study": "dmp-increments", "n": 3})
        f.create_dataset("t_s", data=np.arange(3.0))
        f.create_group("simple").create_dataset("w_p", data=np.ones((2, 6)))
    study = read_study(path)
    assert study.name == "dmp-increments" and study.config == {"study": "dmp-increments", "n": 3}
    assert list(study.arrays) == ["t_s"] and np.array_equal(study.arrays["t_s"], np.arange(3.0))
    assert list(study.groups) == ["simple"] and np.array_equal(study.groups["simple"]["w_p"], np.ones((2, 6)))


def _configured(folder, task, learner, seed, *, profile="default", assignments=(), rounds=None):
    """A small run file whose configuration is resolved as ``pastil run`` resolves it."""
    from pastil.run import resolve_config

    config = cfgmod.to_dict(resolve_config(task, learner, profile=profile, assignments=assignments, rounds=rounds))
    record = dataclasses.replace(synthetic_run(n_rounds=1, n_samples=40, n_features=5), task=task, learner=learner,
                                 seed=seed, config=config)
    folder.mkdir(parents=True, exist_ok=True)
    return write_run(folder / f"{task}_{learner}_default_seed{seed:03d}.h5", record)


def test_one_configuration_admits_each_learners_own_rates_and_each_tasks_own_settings(tmp_path):
    # the attribution's shape: rates set per learner, a Lift-only factor, the other cells left at the profile
    paths = [_configured(tmp_path, "push", "pastil", s, assignments=["learner.alpha_n_per_m2=500"]) for s in (0, 1)]
    paths += [_configured(tmp_path, "push", "ha-pastil", s) for s in (0, 1)]
    paths += [_configured(tmp_path, "lift", "pastil", 0, assignments=["task.demo_z_rise_m=0.005"])]
    configurations = check_one_configuration(paths)
    assert [c.settings for c in configurations[:3]] == [{"learner.alpha_n_per_m2": 500.0}] * 2 + [{}]
    assert configurations[4].settings == {"task.demo_z_rise_m": 0.005}
    assert {c.profile for c in configurations} == {"default"}


@pytest.mark.parametrize("second, named", [
    ({"profile": "thesis"}, "profile default vs thesis"),                               # two profiles
    ({"rounds": 3}, "rounds default vs 3"),                                        # --rounds in one cell
    ({"assignments": ["controller.damping_ratio=0.5"]}, "controller.damping_ratio default vs 0.5"),   # --set
])
def test_runs_of_two_configurations_are_refused_naming_the_setting(tmp_path, second, named):
    first = _configured(tmp_path / "a", "push", "ha-pastil", 0)
    other = _configured(tmp_path / "b", "push", "pastil" if "profile" in second else "ha-pastil", 1, **second)
    with pytest.raises(DataFileError, match=named) as err:
        check_one_configuration([first, other])
    assert str(first) in str(err.value) and str(other) in str(err.value) and "\n" not in str(err.value)


def test_a_tasks_setting_must_agree_between_its_learners(tmp_path):
    paths = [_configured(tmp_path, "lift", "pastil", 0, assignments=["task.demo_z_rise_m=0.005"]),
             _configured(tmp_path, "lift", "ha-pastil", 0)]
    with pytest.raises(DataFileError, match="one task must share.*task.demo_z_rise_m 0.005 vs default"):
        check_one_configuration(paths)


def test_two_files_of_one_cell_and_seed_are_a_duplicate(tmp_path):
    a = _configured(tmp_path / "a", "push", "pastil", 0)
    b = _configured(tmp_path / "b", "push", "pastil", 0)
    with pytest.raises(DataFileError, match="both push/pastil/default seed 0"):
        check_one_configuration([a, b])


def test_pastil_figures_refuses_a_folder_of_two_profiles_in_one_line(tmp_path, capsys):
    from pastil.cli import main

    _configured(tmp_path / "data" / "ours", "push", "ha-pastil", 0)
    _configured(tmp_path / "data" / "theirs", "push", "pastil", 0, profile="thesis")
    assert main(["figures", str(tmp_path / "data"), "--out", str(tmp_path / "figures")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "profile default vs thesis" in err
    assert not (tmp_path / "figures").exists() or not any((tmp_path / "figures").iterdir())
