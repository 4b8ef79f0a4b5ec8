"""What ``pastil inspect`` says of a run file or a folder of run files, as text and as JSON-able data."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

from pastil.errors import DataFileError
from pastil.io.consistency import changed_settings
from pastil.io.frames import costs_table
from pastil.io.readers import open_run, read_run
from pastil.records import ExecutionRecord
from pastil.sim.engines import DEFAULT_ENGINE


def summary(path: str | os.PathLike) -> str:
    """A few lines for ``pastil inspect``: identity, provenance, rounds and costs, final cost, events."""
    run = read_run(path)
    with open_run(path) as f:
        a = f.attrs
        made = f"{a.get('created_utc', '?')}, pastil {a.get('pastil_version', '?')}, " \
               f"commit {str(a.get('git_commit', '?'))[:10]}, schema {int(a['schema_version'])}"
        engine, version = _engine(run, a)
    n = run.t_s.shape[0]
    rate = f"{(n - 1) / (run.t_s[-1] - run.t_s[0]):.0f} Hz" if n > 1 and run.t_s[-1] > run.t_s[0] else "?"
    lines = [
        str(path),
        f"  run          {run.task} / {run.learner} / {run.variant}, seed {run.seed}",
        f"  profile      {run.config.get('profile', 'default')}; settings not at their defaults: "
        + (", ".join(f"{k}={v}" for k, v in changed_settings(run).items()) or "none"),
        f"  written      {made}",
        f"  engine       {engine} {version or '(version not recorded)'}",
        f"  samples      {n} per execution at {rate}, {run.features.shape[1]} features",
        f"  rounds       {len(run.rounds)}; cost of xi_nc per round: "
        + (" ".join(f"{r.nc.cost['total']:.4g}" for r in run.rounds) or "-"),
    ]
    if run.final is not None:
        lines.append(f"  final        {_cost_text(run.final.cost)}")
        lines.append(f"  events       {_events_text(run.final.events)} (final execution)")
    for name, rec in run.evaluations.items():
        lines.append(f"  {name:<12} {_cost_text(rec.cost)}")
    limits = [(r.index, kind, getattr(r, kind).limits) for r in run.rounds for kind in ("nc", "corr")
              if getattr(r, kind).limits is not None]
    if limits:
        beyond = [f"{i}{'c' if kind == 'corr' else ''}" for i, kind, lim in limits if lim[0] > 1.0]
        worst = max(lim[0] for _, _, lim in limits)
        lines.append(f"  limits       largest joint speed {worst:.2f}x the rated limit; beyond it in "
                     + (f"{len(beyond)} of {len(limits)} executions (rounds {' '.join(beyond)}; c = corrected)"
                        if beyond else "no execution"))
    return "\n".join(lines)


def summary_data(path: str | os.PathLike) -> dict[str, Any]:
    """The facts of :func:`summary` as a JSON-able dict (``pastil inspect --json``)."""
    run = read_run(path)
    with open_run(path) as f:
        written = {k: (f.attrs[k].item() if hasattr(f.attrs[k], "item") else str(f.attrs[k]))
                   for k in ("created_utc", "pastil_version", "git_commit", "schema_version") if k in f.attrs}
        engine, version = _engine(run, f.attrs)

    def execution(rec: ExecutionRecord) -> dict[str, Any]:
        return {"cost": rec.cost, "events": [[name, t] for name, t in rec.events]}

    return {"path": str(path), "kind": "run", "task": run.task, "learner": run.learner, "variant": run.variant,
            "seed": run.seed, "profile": run.config.get("profile", "default"),
            "changed_settings": changed_settings(run), "written": written,
            "engine": {"name": engine, "version": version}, "samples": int(run.t_s.shape[0]),
            "rounds": [{"index": r.index, "cost": r.nc.cost} for r in run.rounds],
            "final": execution(run.final) if run.final is not None else None,
            "evaluations": {name: execution(rec) for name, rec in run.evaluations.items()}}


def folder_summary_data(folder: str | os.PathLike) -> dict[str, Any]:
    """``pastil inspect DIR --json`` of a folder of run files that is not a sweep: the ``*.h5`` directly in it.

    Returns
    -------
    dict
        ``runs`` (how many complete run files), ``groups`` (per task, learner and variant: the seeds and the mean
        final cost) and ``skipped`` (file -> why it is not a complete run file).

    Raises
    ------
    pastil.errors.DataFileError
        The folder holds no ``.h5`` file at all.
    """
    runs, skipped = [], {}
    for path in sorted(Path(folder).glob("*.h5")):
        try:
            open_run(path).close()
            runs.append(path)
        except DataFileError as exc:
            skipped[str(path)] = str(exc)
    if not runs and not skipped:
        raise DataFileError(f"{folder}: no run files (*.h5) and no sweep manifest")
    groups = []
    if runs:
        table = costs_table(runs)
        final = table[(table["label"] == "final") & (table["component"] == "total")]
        for (task, learner, variant), g in table.groupby(["task", "learner", "variant"], sort=False):
            costs = final[(final["task"] == task) & (final["learner"] == learner) & (final["variant"] == variant)]
            groups.append({"task": task, "learner": learner, "variant": variant,
                           "seeds": sorted(int(s) for s in g["seed"].unique()),
                           "mean_final_cost": float(costs["value"].mean()) if len(costs) else None})
    return {"path": str(folder), "kind": "folder", "runs": len(runs), "groups": groups, "skipped": skipped}


def folder_summary(folder: str | os.PathLike) -> str:
    """A few lines for ``pastil inspect DIR`` of a folder of run files that is not a sweep."""
    data = folder_summary_data(folder)
    lines = [str(folder), f"  runs         {data['runs']} complete run files"
             + (f", {len(data['skipped'])} other .h5 files" if data["skipped"] else "")]
    if data["groups"]:
        lines.append("  per task / learner / variant: seeds, mean final cost")
        for g in data["groups"]:
            cost = "-" if g["mean_final_cost"] is None else f"{g['mean_final_cost']:.4g}"
            lines.append(f"    {g['task']} / {g['learner']} / {g['variant']}: {_seeds_text(g['seeds'])}, {cost}")
    lines += [f"  skipped      {reason}" for reason in data["skipped"].values()]
    return "\n".join(lines)


def _seeds_text(seeds: list[int]) -> str:
    """``[0, 1, 2, 5]`` -> ``"0-2,5"``, the syntax of every ``--seeds``."""
    parts: list[str] = []
    for seed in seeds:
        if parts and int(parts[-1].rpartition("-")[2]) == seed - 1:
            parts[-1] = f"{parts[-1].partition('-')[0]}-{seed}"
        else:
            parts.append(str(seed))
    return ",".join(parts)


def _cost_text(cost: Mapping[str, float]) -> str:
    parts = ", ".join(f"{k} {v:.4g}" for k, v in cost.items() if k != "total")
    return f"cost {cost['total']:.4g}" + (f" ({parts})" if parts else "")


def _engine(run, attrs) -> tuple[str, str | None]:
    """The engine a run ran in and the version its file records (files from before the second engine: PyBullet)."""
    engine = run.config.get("engine", DEFAULT_ENGINE)
    version = attrs.get(f"{engine}_version")
    return engine, None if version is None else str(version)


def _events_text(events, most: int = 3) -> str:
    """Each event with its time; a kind that comes more than ``most`` times (a contact that chatters, as MuJoCo's
    can, starts and ends dozens of times) as its count and its first and last time, so the line stays readable."""
    times: dict[str, list[float]] = {}
    for name, t in events:
        times.setdefault(name, []).append(t)
    if all(len(ts) <= most for ts in times.values()):
        return ", ".join(f"{name} at {t:.2f} s" for name, t in events) or "none"
    return "; ".join(", ".join(f"{name} at {t:.2f} s" for t in ts) if len(ts) <= most
                     else f"{name} {len(ts)} times, {ts[0]:.2f}-{ts[-1]:.2f} s" for name, ts in times.items())
