"""Configuration overrides: dotted keys into nested frozen dataclasses, typed parsing, refusals, JSON round trip."""

from __future__ import annotations

import dataclasses
import json

import pytest

from pastil.config import apply_overrides, check_range, from_dict, keys, load_toml, parse_assignments, resolve, to_dict


@dataclasses.dataclass(frozen=True)
class Oracle:
    max_force_n: float = 148.5
    gains: tuple[float, float] = (300.0, 40.0)

    def __post_init__(self):
        check_range("max_force_n", self.max_force_n, low=0.0, high=297.0, low_inclusive=False)


@dataclasses.dataclass(frozen=True)
class Task:
    name: str = "push"
    line_y_m: float | None = None
    oracle: Oracle = Oracle()


@dataclasses.dataclass(frozen=True)
class Learner:
    alpha: float = 1.0
    beta: float = 0.5
    n_features: int = 25
    learn_stiffness: bool = True
    offsets: tuple[float, ...] = (0.01, 0.02, 0.03)


@dataclasses.dataclass(frozen=True)
class Run:
    rounds: int = 10
    task: Task = Task()
    learner: Learner = Learner()
    second_oracle: Oracle | None = None


def test_set_overrides_parse_by_field_type():
    cfg = resolve(Run(), assignments=[
        "learner.alpha=2.5", "task.oracle.max_force_n=150", "rounds=12", "learner.learn_stiffness=false",
        "learner.offsets=[0.1, 0.2]", "task.oracle.gains=1,2", "task.name=lift", "task.line_y_m=0.05",
    ])
    assert cfg.rounds == 12 and type(cfg.rounds) is int
    assert cfg.learner.alpha == 2.5 and cfg.learner.beta == 0.5
    assert cfg.task.oracle.max_force_n == 150.0 and type(cfg.task.oracle.max_force_n) is float
    assert cfg.learner.learn_stiffness is False
    assert cfg.learner.offsets == (0.1, 0.2)
    assert cfg.task.oracle.gains == (1.0, 2.0)
    assert cfg.task == Task(name="lift", line_y_m=0.05, oracle=Oracle(150.0, (1.0, 2.0)))
    assert resolve(cfg, assignments=["task.line_y_m=none"]).task.line_y_m is None
    assert resolve(cfg, assignments=["second_oracle.max_force_n=90"]).second_oracle == Oracle(max_force_n=90.0)


def test_toml_then_set_with_set_winning(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("rounds = 15\n[learner]\nalpha = 3\noffsets = [1.0, 2]\n[task.oracle]\nmax_force_n = 100.0\n")
    assert load_toml(path) == {"rounds": 15, "learner.alpha": 3, "learner.offsets": [1.0, 2],
                               "task.oracle.max_force_n": 100.0}
    cfg = resolve(Run(), toml_path=path, assignments=["learner.alpha=4"])
    assert (cfg.rounds, cfg.learner.alpha, cfg.learner.offsets, cfg.task.oracle.max_force_n) == (
        15, 4.0, (1.0, 2.0), 100.0)
    assert type(cfg.learner.alpha) is float


def test_unknown_key_named_with_close_valid_keys():
    with pytest.raises(ValueError, match=r"unknown configuration key 'learner\.alpah'.*did you mean 'learner\.alpha'"
                       r".*valid under 'learner': alpha, beta, n_features"):
        resolve(Run(), assignments=["learner.alpah=2"])
    with pytest.raises(ValueError, match=r"'task\.oracle\.max_force'.*'task\.oracle\.max_force_n'"):
        apply_overrides(Run(), {"task.oracle.max_force": 1.0})
    with pytest.raises(ValueError, match=r"unknown configuration key 'round'.*valid at the top level: rounds"):
        resolve(Run(), assignments=["round=3"])


@pytest.mark.parametrize("assignment, expected", [
    ("rounds=2.5", r"'rounds' expects int, got '2.5'"),
    ("learner.alpha=fast", r"'learner.alpha' expects float, got 'fast'"),
    ("learner.learn_stiffness=maybe", r"'learner.learn_stiffness' expects bool, got 'maybe'"),
    ("task.oracle.gains=1,2,3", r"'task.oracle.gains' expects 2 values .* got 3"),
    ("learner.offsets=1,x", r"'learner.offsets' expects tuple\[float, \.\.\.\], got '1,x'"),
    ("learner=3", r"'learner' is a group of settings; set one of learner.alpha"),
    ("rounds.x=3", r"'rounds' is a single setting"),
])
def test_wrong_text_refused_naming_key_type_and_value(assignment, expected):
    with pytest.raises(ValueError, match=expected):
        resolve(Run(), assignments=[assignment])


@pytest.mark.parametrize("key, value, expected", [
    ("rounds", 2.0, r"'rounds' expects int, got 2.0"),
    ("rounds", True, r"'rounds' expects int, got True"),
    ("learner.alpha", "2.5", r"'learner.alpha' expects float, got '2.5'"),
    ("learner.learn_stiffness", 1, r"expects bool, got 1"),
    ("task.name", 3, r"'task.name' expects str, got 3"),
    ("learner.offsets", 0.1, r"'learner.offsets' expects tuple"),
])
def test_wrong_typed_value_refused(key, value, expected):
    with pytest.raises(ValueError, match=expected):
        apply_overrides(Run(), {key: value})


@pytest.mark.parametrize("assignment", ["learner.alpha=nan", "learner.alpha=inf", "learner.offsets=1,-inf",
                                        "task.line_y_m=nan"])
def test_non_finite_refused(assignment):
    key = assignment.split("=")[0]
    with pytest.raises(ValueError, match=rf"'{key}' must be a finite number"):
        resolve(Run(), assignments=[assignment])


def test_nan_in_toml_refused(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[learner]\nbeta = nan\n")
    with pytest.raises(ValueError, match=r"'learner.beta' must be a finite number, got nan"):
        resolve(Run(), toml_path=path)


def test_post_init_range_check_surfaces_as_one_line():
    with pytest.raises(ValueError, match=r"^task\.oracle: max_force_n must be in \(0, 297\], got 300\.0$"):
        resolve(Run(), assignments=["task.oracle.max_force_n=300"])


def test_bad_set_syntax_and_bad_toml(tmp_path):
    with pytest.raises(ValueError, match=r"--set expects key=value.*'alpha'"):
        parse_assignments(["alpha"])
    bad = tmp_path / "bad.toml"
    bad.write_text("rounds = = 3")
    with pytest.raises(ValueError, match=r"bad\.toml: invalid TOML"):
        load_toml(bad)
    with pytest.raises(ValueError, match=r"cannot read configuration file .*missing\.toml"):
        load_toml(tmp_path / "missing.toml")


def test_json_round_trip_rebuilds_equal_config():
    cfg = resolve(Run(), assignments=["learner.alpha=2.5", "task.oracle.gains=1,2", "task.line_y_m=0.1",
                                      "second_oracle.gains=3,4"])
    data = json.loads(json.dumps(to_dict(cfg), sort_keys=True))
    assert data["learner"]["offsets"] == [0.01, 0.02, 0.03]
    assert from_dict(Run, data) == cfg
    assert from_dict(Run(), data) == cfg
    assert from_dict(Run, {"rounds": 3}) == Run(rounds=3)
    with pytest.raises(ValueError, match=r"unknown configuration key 'learner\.gamma'"):
        from_dict(Run, {"learner": {"gamma": 1.0}})
    with pytest.raises(ValueError, match=r"'rounds' expects int, got 2\.5"):
        from_dict(Run, {"rounds": 2.5})


@dataclasses.dataclass(frozen=True)
class TaskBase:
    duration_s: float = 5.2


@dataclasses.dataclass(frozen=True)
class PushTask(TaskBase):
    edge_y_m: float = 0.25


@dataclasses.dataclass(frozen=True)
class Generic:
    task: TaskBase = TaskBase()


def test_instance_template_sets_fields_of_a_subclass_held_in_a_base_annotated_field():
    template = Generic(task=PushTask())
    cfg = resolve(template, assignments=["task.edge_y_m=0.3"])
    assert cfg.task == PushTask(edge_y_m=0.3)
    assert keys(template) == ["task.duration_s", "task.edge_y_m"]
    assert from_dict(template, to_dict(cfg)) == cfg


def test_keys_lists_every_setting():
    assert keys(Run) == ["rounds", "task.name", "task.line_y_m", "task.oracle.max_force_n", "task.oracle.gains",
                         "learner.alpha", "learner.beta", "learner.n_features", "learner.learn_stiffness",
                         "learner.offsets", "second_oracle.max_force_n", "second_oracle.gains"]


def test_a_control_rate_changed_alone_warns_that_learning_changes_rate_and_says_how_to_keep_100_hz():
    import warnings

    from pastil.config.run_config import LogRateWarning, RunConfig, check_log_rate

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the default and a matched pair say nothing
        assert check_log_rate(RunConfig(task=None, learner=None)) == 100.0
        assert check_log_rate(RunConfig(task=None, learner=None, control_dt_s=0.002, log_every=5)) == 100.0
    with pytest.warns(LogRateWarning, match=r"learning at 50 Hz \(control_dt_s 0.002 s, log_every 10\).*"
                                            r"log_every=5 keeps 100 Hz"):
        assert check_log_rate(RunConfig(task=None, learner=None, control_dt_s=0.002)) == 50.0
    with pytest.warns(LogRateWarning, match=r"learning at 33.3333 Hz .*assume$"):  # no log_every keeps 100 Hz
        check_log_rate(RunConfig(task=None, learner=None, control_dt_s=0.003))
