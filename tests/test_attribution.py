"""The attribution: its configurations resolve to a profile with exactly one factor switched, the table marks a
factor as flipping a claim exactly when the verdict changes, and one tiny attribution (push, two learners, one
seed, one round of 2.5 s) writes its CSV, Markdown and figure and is resumed without re-running."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path

import h5py
import pandas as pd
import pytest

import analysis.attribution_table as attribution_analysis
from analysis.claims import NOT_COMPUTABLE, NOT_SUPPORTED, SUPPORTED, Claim, Verdict
from pastil import config as cfgmod
from pastil.cli import main
from pastil.config.profiles import FACTORS
from pastil.config.variants import VARIANTS
from pastil.experiments import attribution
from pastil.experiments.attribution import (
    CONFIGURATIONS,
    assignments,
    configuration_grid,
    parse_configurations,
    with_bases,
)
from pastil.experiments.sweep.driver import Summary
from pastil.learning import LEARNERS
from pastil.run import resolve_config
from pastil.tasks import TASKS
from test_claims import finals


def _flat(cfg) -> dict:
    def walk(d, prefix):
        for k, v in d.items():
            if isinstance(v, dict):
                yield from walk(v, f"{prefix}{k}.")
            else:
                yield f"{prefix}{k}", v
    return dict(walk(cfgmod.to_dict(cfg), ""))


def _resolved(name: str) -> dict[tuple[str, str], object]:
    """Every (task, learner) cell of a configuration as its sweep would resolve it; the cells its grid leaves out
    are its base's, as the analysis reads them."""
    config = CONFIGURATIONS[name]
    cells = {(t, lr): resolve_config(t, lr, profile=config.profile) for t in TASKS for lr in LEARNERS}
    for block in configuration_grid(name, 0).blocks:
        for task in block.tasks:
            for learner in block.learners:
                cells[task, learner] = resolve_config(task, learner, profile=block.profile,
                                                      assignments=block.assignments)
    return cells


def test_the_configurations_are_both_profiles_and_each_factor_switched_from_each():
    departures = [n for n, f in FACTORS.items() if f.departure]
    alternatives = [n for n, f in FACTORS.items() if not f.departure]
    assert alternatives and departures  # both kinds are exercised below
    around_thesis = [n for n in alternatives if FACTORS[n].profiles == ("thesis",)]
    assert around_thesis and all(FACTORS[n].silence for n in around_thesis)  # silences' values, thesis side only
    expected = ({"default", "thesis"} | {f"default+{n}" for n in FACTORS if n not in around_thesis}
                | {f"thesis-{n}" for n in departures} | {f"thesis+{n}" for n in alternatives})
    assert len(CONFIGURATIONS) == 2 + 2 * len(departures) + 2 * len(alternatives) - len(around_thesis)
    assert set(CONFIGURATIONS) == expected
    names = list(CONFIGURATIONS)
    for name, config in CONFIGURATIONS.items():
        if config.base is not None:  # a base runs (and is tabulated) before what borrows from it
            assert names.index(config.base) < names.index(name)


@pytest.mark.parametrize("key, switched", [
    ("controller.inertia", (("default+inertia", "default", "unit"), ("thesis-inertia", "thesis", "robot"))),
    ("engine", (("default+engine", "default", "mujoco"), ("thesis+engine", "thesis", "mujoco"))),
])
def test_a_factor_is_switched_alone_from_each_profile(key, switched):
    for name, profile, value in switched:
        base = {(t, lr): _flat(resolve_config(t, lr, profile=profile)) for t in TASKS for lr in LEARNERS}
        for cell, cfg in _resolved(name).items():
            flat = _flat(cfg)
            assert flat[key] == value
            assert base[cell][key] != value
            assert {k for k in flat if flat[k] != base[cell][k]} == {key}, (name, cell)


def test_every_configuration_is_its_profile_with_its_factors_typed_overrides():
    for name, config in CONFIGURATIONS.items():
        for (task, learner), cfg in _resolved(name).items():
            base = resolve_config(task, learner, profile=config.profile)
            overrides = config.overrides(task, learner)
            # the --set text of the blocks parses back to exactly the factor's typed values
            assert cfg == cfgmod.apply_overrides(base, overrides), (name, task, learner)
            assert (cfg != base) == bool(overrides), (name, task, learner)


def test_cells_a_factor_leaves_unchanged_are_not_run_again():
    cells = {(t, lr) for b in configuration_grid("default+lift-z-rise", "0-9").blocks
             for t in b.tasks for lr in b.learners}
    assert cells == {("lift", lr) for lr in LEARNERS}
    assert configuration_grid("default+lift-z-rise", 0, tasks="push").blocks == ()
    block, ablations = configuration_grid("thesis", "0-9", rounds=2, extra=["task.duration_s=2.5"]).blocks
    for b in (block, ablations):
        assert (b.profile, b.rounds, b.seeds, b.assignments) == ("thesis", 2, tuple(range(10)),
                                                                 ("task.duration_s=2.5",))
    assert (ablations.tasks, ablations.learners) == (("reuse",), ("ha-pastil",))
    assert set(ablations.variants) == set(VARIANTS) - {"default"}


def test_the_ablations_run_where_a_factor_touches_reuse_ha_pastil_and_are_borrowed_elsewhere():
    def ablation_blocks(name, **kw):
        return [b for b in configuration_grid(name, 0, **kw).blocks if b.variants != ("default",)]

    assert len(ablation_blocks("default+inertia")) == 1  # the law changes every cell, the ablations' too
    assert ablation_blocks("default+lift-z-rise") == []  # Lift only: its ablations are the profile's
    assert ablation_blocks("default", ablations=False) == [] and ablation_blocks("default", tasks="push,lift") == []


def test_assignment_text_and_names():
    assert assignments({"b.x": (1.5, 2.0), "a.y": None, "c": True, "d": 0.005, "e": "unit", "f": 3}) == (
        "a.y=none", "b.x=1.5,2.0", "c=true", "d=0.005", "e=unit", "f=3")
    assert with_bases(["thesis-forcing", "default+inertia"]) == ("default", "default+inertia", "thesis",
                                                                 "thesis-forcing")
    assert parse_configurations("thesis,default") == ("default", "thesis")
    with pytest.raises(ValueError, match=r"unknown configuration\(s\) \['defualt'\]; expected some of: default"):
        parse_configurations("defualt")


def test_unknown_configuration_is_one_line(capsys, tmp_path):
    assert main(["attribution", "--out", str(tmp_path), "--configurations", "default,nope"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("pastil: error: unknown configuration(s) ['nope']") and err.count("\n") == 1
    assert not any(tmp_path.iterdir())  # refused before any work


def test_an_interrupted_sweep_stops_the_attribution(monkeypatch, tmp_path):
    started = []

    def interrupted(grid, out, **kw):
        started.append(Path(out).name)
        return Summary(out=Path(out), total=1, pending=1, interrupted=True)

    monkeypatch.setattr(attribution, "run_sweep", interrupted)
    with pytest.raises(KeyboardInterrupt), contextlib.redirect_stdout(io.StringIO()):
        attribution.run_attribution(tmp_path, 0, configurations="default+inertia,thesis")
    assert started == ["default"]


def _claims(*holds) -> list[Verdict]:
    status = {True: SUPPORTED, False: NOT_SUPPORTED, None: NOT_COMPUTABLE}
    return [Verdict(Claim(f"c{i}", "Push (5.1)", "5.1", f"claim {i}", "a test", lambda ev: (True, {})), status[h],
                    {"value": i}, reason="" if h is not None else f"needs runs {i}") for i, h in enumerate(holds)]


def test_a_factor_flips_a_claim_exactly_when_the_decided_verdict_changes():
    verdicts = {"default": _claims(True, False, None, True, None),
                "default+inertia": _claims(False, False, True, True, None),
                "default+forcing": _claims(True, True, None, None, None),
                "thesis": _claims(False, True, None, True, True),
                "thesis-inertia": _claims(True, True, None, True, True)}
    bases = {n: CONFIGURATIONS[n].base for n in verdicts}
    table = attribution_analysis.claims_table(verdicts, bases)
    assert list(table.columns) == ["claim", *verdicts, "flipped by", "robustly flipped by", "undecided by"]
    assert list(table["flipped by"]) == ["default+inertia; thesis-inertia", "default+forcing", "", "", ""]
    assert list(table["robustly flipped by"]) == [""] * 5  # no jackknife, no robust flip
    assert list(table["undecided by"]) == ["", "", "default+inertia", "default+forcing", ""]
    assert list(table["default+inertia"]) == ["NOT supported", "NOT supported", "supported", "supported",
                                              "not computable"]
    # a claim's row is named by its id and text
    assert list(table.claim) == [f"c{i}: claim {i}" for i in range(5)]
    evidence = attribution_analysis.evidence_table(verdicts)
    assert evidence.loc[1, "default+forcing"] == "value 1" and evidence.loc[2, "default"] == "needs runs 2"
    with pytest.raises(ValueError, match="different numbers of claims"):
        attribution_analysis.claims_table({"default": _claims(True), "thesis": _claims(True, True)}, bases)


def test_a_flip_is_robust_only_when_both_its_verdicts_survive_leaving_out_any_one_seed():
    verdicts = {"default": _claims(True, True), "default+inertia": _claims(False, False),
                "thesis": _claims(True, True), "thesis-inertia": _claims(False, True)}
    bases = {n: CONFIGURATIONS[n].base for n in verdicts}
    stability = {"default": attribution_analysis.Stability((4, 4), 4),
                 "default+inertia": attribution_analysis.Stability((4, 3), 4),
                 "thesis": attribution_analysis.Stability((0, 0), 0),  # under three seeds: no subsets
                 "thesis-inertia": attribution_analysis.Stability((0, 0), 0)}
    table = attribution_analysis.claims_table(verdicts, bases, stability)
    assert list(table["flipped by"]) == ["default+inertia; thesis-inertia", "default+inertia"]
    assert list(table["robustly flipped by"]) == ["default+inertia", ""]
    cells = attribution_analysis.stability_table(verdicts, stability)
    assert list(cells["default+inertia"]) == ["4/4", "3/4"] and list(cells["thesis"]) == ["–", "–"]


def test_the_jackknife_finds_the_verdict_that_hangs_on_one_seed(tmp_path):
    # Lift: HA-PASTIL ends at 0.10 in every seed; PASTIL at 0.12, except 0.02 in seed 2. On all three seeds PASTIL's
    # mean (0.0867) is the lowest, so "HA-PASTIL lowest" fails; without seed 2 it holds, without seed 0 or 1 not.
    paths = finals(tmp_path, "lift", {"ha-pastil": [0.10] * 3, "pastil": [0.12, 0.12, 0.02],
                                      "position-only": [0.5] * 3, "mean-var": [0.5] * 3})
    verdicts, stability = attribution_analysis.jackknife(paths, claims=("lift-lowest", "push-lowest"))
    assert [v.status for v in verdicts] == [NOT_SUPPORTED, NOT_COMPUTABLE]
    assert stability == attribution_analysis.Stability((2, 3), 3)  # a missing task stays missing in every subset
    assert [stability.stable(0), stability.stable(1)] == [False, True]
    # a subset is the same evidence as the files of its seeds alone
    from analysis.claims import Evidence, evaluate
    evidence = Evidence(paths)
    without = evidence.without_seed(2)
    kept = [p for p in paths if not p.stem.endswith("seed002")]
    assert evidence.seeds == [0, 1, 2] and without.seeds == [0, 1] and without.paths == kept
    assert without.costs.reset_index(drop=True).equals(Evidence(kept).costs.reset_index(drop=True))
    assert ([v.status for v in attribution_analysis.claimsmod.decide(without, ("lift-lowest",))]
            == [v.status for v in evaluate(kept, claims=("lift-lowest",))] == [SUPPORTED])
    assert len(evidence.paths) == 12  # the subset leaves its source whole


TINY = ["--tasks", "push", "--learners", "ha-pastil,pastil", "--seeds", "0", "--rounds", "1",
        "--set", "task.duration_s=2.5", "--workers", "1"]
#: Three configurations with runs of their own (the engine's on MuJoCo), and one (lift-z-rise, on Push) that
#: borrows all of its profile's.
CONFIGS = "default+inertia,default+lift-z-rise,default+engine"
OUTPUTS = ("attribution.csv", "attribution_evidence.csv", "attribution_stability.csv", "final_costs.csv",
           "attribution.md", "attribution.png", "attribution.pdf")


def _state(out: Path) -> tuple[dict, dict]:
    runs = {p: p.stat().st_mtime_ns for p in sorted(out.rglob("*.h5"))}
    return runs, {name: (out / name).read_bytes() for name in OUTPUTS}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny attribution, run once: (folder, what it printed, its run files' mtimes and outputs)."""
    out = tmp_path_factory.mktemp("attribution")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["attribution", "--out", str(out), "--configurations", CONFIGS, *TINY]) == 0
    return out, printed.getvalue(), _state(out)


@pytest.mark.slow
def test_tiny_attribution_writes_its_table_and_resumes_without_running(tiny):
    out, printed, (runs, outputs) = tiny
    assert "configuration default: 2 runs (2 done" in printed
    assert "configuration default+inertia: 2 runs (2 done" in printed
    assert "configuration default+engine: 2 runs (2 done" in printed
    assert "configuration default+lift-z-rise: 0 runs" in printed and "attribution: 4 configurations in" in printed
    assert len(runs) == 6 and outputs["attribution.png"] and outputs["attribution.pdf"]
    engines = {}
    for path in runs:
        with h5py.File(path) as f:
            engines[path.relative_to(out).parts[0]] = json.loads(f.attrs["config"])["engine"]
    assert engines == {"default": "pybullet", "default+inertia": "pybullet", "default+engine": "mujoco"}
    table = pd.read_csv(out / "attribution.csv", keep_default_na=False)
    assert list(table.columns) == ["claim", "default", "default+inertia", "default+lift-z-rise", "default+engine",
                                   "flipped by", "robustly flipped by", "undecided by"]
    # one seed: no jackknife
    assert set(pd.read_csv(out / "attribution_stability.csv").iloc[:, 1:].to_numpy().ravel()) == {"–"}
    assert set(table.iloc[:, 1:5].to_numpy().ravel()) <= set(attribution_analysis.VERDICTS.values())
    # the lift-z-rise column is its profile's runs, so it agrees with it everywhere
    assert (table["default+lift-z-rise"] == table["default"]).all()
    assert "default+lift-z-rise" not in " ".join(table["flipped by"])
    costs = pd.read_csv(out / "final_costs.csv")
    assert set(zip(costs.configuration, costs.learner)) == {(c, lr) for c in ("default", "default+inertia",
                                                                              "default+lift-z-rise", "default+engine")
                                                           for lr in ("ha-pastil", "pastil")}
    assert "| default+lift-z-rise | the default profile with lift-z-rise" in outputs["attribution.md"].decode()

    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["attribution", "--out", str(out), "--configurations", CONFIGS, *TINY]) == 0
    assert "configuration default: 2 runs (0 done, 2 already complete" in printed.getvalue()
    again_runs, again_outputs = _state(out)
    assert again_runs == runs  # no run file rewritten
    assert again_outputs == outputs  # the same folders draw the same bytes


@pytest.mark.slow
def test_analysis_alone_reads_the_folders_and_marks_a_flip(tiny, tmp_path, monkeypatch, capsys):
    out = tmp_path / "copy"
    shutil.copytree(tiny[0], out)
    for name in OUTPUTS:
        (out / name).unlink()
    inertia_runs = []

    def fabricated(paths):
        # a verdict that depends on which configuration's folder the runs come from
        inertia = any("default+inertia" in str(p) for p in paths)
        inertia_runs.append(inertia)
        return _claims(not inertia, True), attribution_analysis.Stability((3, 2), 3)

    monkeypatch.setattr(attribution_analysis, "jackknife", fabricated)
    assert main(["attribution", "--out", str(out), "--analyse-only"]) == 0
    assert all((out / name).is_file() for name in OUTPUTS)
    assert sorted(inertia_runs) == [False, False, False, True]
    table = pd.read_csv(out / "attribution.csv", keep_default_na=False)
    assert list(table["flipped by"]) == ["default+inertia", ""]
    assert list(table["robustly flipped by"]) == ["default+inertia", ""]  # both sides reached by 3 of 3 subsets
    assert list(pd.read_csv(out / "attribution_stability.csv")["default"]) == ["3/3", "2/3"]
    capsys.readouterr()
    assert main(["attribution", "--out", str(tmp_path / "empty"), "--analyse-only"]) == 1
    assert "no configuration of the attribution has a sweep folder" in capsys.readouterr().err


def test_the_explanation_names_the_factors_by_the_profiles_verdicts_and_marks_what_hangs_on_one_seed():
    s, n, c = "supported", "NOT supported", "not computable"
    table = pd.DataFrame([
        # claim, default, default+inertia, thesis, thesis-inertia, flipped, robust, undecided
        ("a: both", s, s, s, s, "", "", ""),
        ("b: thesis only", n, s, s, n, "default+inertia; thesis-inertia", "default+inertia", ""),
        ("c: ours only", s, s, n, n, "", "", ""),
        ("d: neither", n, n, n, s, "thesis-inertia", "thesis-inertia", "default+inertia"),
        ("e: neither, with data missing", n, c, n, n, "", "", "default+inertia"),
    ], columns=["claim", "default", "default+inertia", "thesis", "thesis-inertia", "flipped by",
                "robustly flipped by", "undecided by"])
    stability = {"default": attribution_analysis.Stability((3, 3, 3, 3, 3), 3),
                 "thesis": attribution_analysis.Stability((3, 3, 2, 3, 3), 3)}
    explained = attribution_analysis.explanation_table(table, stability)
    assert list(explained.claim) == ["a", "b", "c", "d", "e"]
    assert list(explained["thesis profile"]) == ["✔", "✔", "✘°", "✘", "✘"]
    assert list(explained["default"]) == ["✔", "✘", "✔", "✘", "✘"]
    assert list(explained["what explains it"]) == [
        "holds under both",
        "explained by **`default+inertia`**, which makes it hold; `thesis-inertia`° makes it fail",
        "fails only under the thesis profile; no single factor makes it hold there",
        "fails under both; **unexplained**: no `default+` configuration makes it hold; `thesis-inertia` makes it "
        "hold; not computable under `default+inertia` (runs diverged)",
        "fails under both; **unexplained**: no `default+` configuration makes it hold; not computable under "
        "`default+inertia` (runs diverged)",
    ]
    assert attribution_analysis.explanation_counts(explained) == (
        "Of the 5 run claims, 1 hold under both profiles, 2 fail under both (2 of them unexplained), 1 hold only "
        "under the thesis profile and 1 only under ours.")
    assert attribution_analysis.explanation_table(table.drop(columns="thesis"), stability) is None


def test_a_thesis_verdict_is_robust_only_if_it_holds_at_every_swept_value_of_the_silences():
    s, n, c = "supported", "NOT supported", "not computable"
    table = pd.DataFrame([
        # claim, thesis, thesis-friction (mu 0.5), thesis+rate-2ms, thesis-inertia (a departure, not a silence)
        ("a: everywhere", s, s, s, n),
        ("b: at 1 ms only", s, n, n, s),
        ("c: nowhere", n, n, n, s),
        ("d: where decided", s, c, s, s),
        ("e: only at another value", n, s, c, n),
    ], columns=["claim", "thesis", "thesis-friction", "thesis+rate-2ms", "thesis-inertia"])
    stability = {"thesis": attribution_analysis.Stability((3, 2, 3, 3, 3), 3)}
    robust = attribution_analysis.robustness_table(table, stability)
    assert list(robust["thesis profile"]) == ["✔", "✔°", "✘", "✔", "✘"]
    assert list(robust.robustness) == [
        "holds at every swept value", "holds at some: `thesis`", "holds at none",
        "holds at every swept value (not computable at `thesis-friction`)",
        "holds at some: `thesis-friction` (not computable at `thesis+rate-2ms`)"]
    assert list(robust["values"]) == ["3 of 3", "3 of 3", "3 of 3", "2 of 3", "2 of 3"]
    assert attribution_analysis.robustness_table(table.drop(columns=["thesis-friction", "thesis+rate-2ms"])) is None
