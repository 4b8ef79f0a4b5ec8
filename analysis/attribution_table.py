"""The attribution's table: the thesis's claims × configurations, and which factor flips which claim.

Read from the folders of :func:`pastil.experiments.attribution.run_attribution` alone (no simulation): each
configuration's runs are the complete run files its sweep manifest lists, plus, for a one-factor configuration, the runs
of the (task, learner) cells its factor leaves unchanged, read from its base profile's folder (they would be
bit-identical). Every configuration's runs go through :func:`analysis.claims.evaluate` (the scorecard's claims on run
files).

A factor *flips* a claim when the verdict of its one-factor configuration is decided (supported or not) and differs
from its base's decided verdict; when only one of the two is decided (e.g. every run of a cell failed), the factor is
listed as leaving the claim *undecided* instead, since missing data says nothing about the claim.

Each verdict is also decided again without each seed in turn (the jackknife, :func:`jackknife`): a verdict is
*stable* when every such subset reaches it, and a flip is *robust* when the verdicts on both of its sides are. A
flip that is not robust hangs on one seed's runs: more seeds could undo it.

Written into the attribution folder: ``attribution.csv`` (verdicts, "flipped by", "robustly flipped by",
"undecided by"), ``attribution_evidence.csv`` (the evidence of each verdict), ``attribution_stability.csv`` (of each
verdict, how many leave-one-seed-out subsets reach it), ``final_costs.csv`` (final cost per configuration,
task and learner over seeds), ``attribution.md`` (all three, the legend and the runs behind each column) and the
figure ``attribution.png``/``.pdf``.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from analysis import claims as claimsmod
from analysis import style
from analysis.learning import LEARNER_ORDER
from analysis.tables import final_costs, markdown
from pastil._util.writing import write_file
from pastil.errors import PastilError
from pastil.experiments.attribution import CONFIGURATIONS, parse_configurations, with_bases
from pastil.io import manifest as mf
from pastil.tasks import TASKS

__all__ = ["VERDICTS", "JACKKNIFE_MIN_SEEDS", "ConfigurationRuns", "configuration_runs", "jackknife", "changes",
           "claims_table", "evidence_table", "stability_table", "explanation_table", "robustness_table",
           "explanation_counts",
           "final_cost_table", "figure", "write_attribution"]

#: A claim's ``holds`` -> the cell of the table.
VERDICTS = {True: "supported", False: "NOT supported", None: "not computable"}
#: The claims the attribution decides: those on run files. The appendix studies run once, under our controller,
#: whatever the configuration, so their claims would read the same in every column.
RUN_CLAIMS = tuple(cid for cid, c in claimsmod.CLAIMS.items() if not c.group.startswith("Appendix"))
#: What a one-factor configuration did to a claim relative to its base (see the module docstring).
FLIP, UNDECIDED = "flip", "undecided"
#: Fewest seeds the jackknife needs: with two, each subset holds one seed, on which no claim's t-test is decided.
JACKKNIFE_MIN_SEEDS = 3


@dataclass(frozen=True)
class Stability:
    """Of each claim's verdict on a configuration's runs, how many leave-one-seed-out subsets reach it.

    Attributes
    ----------
    agreeing : tuple of int
        Per claim, the subsets whose verdict (supported, not supported or not computable) is the one on all seeds.
    subsets : int
        The subsets: one per seed, or 0 when there are fewer than :data:`JACKKNIFE_MIN_SEEDS` seeds.
    """

    agreeing: tuple[int, ...]
    subsets: int

    def stable(self, i: int) -> bool | None:
        """Whether every subset reaches claim ``i``'s verdict; None without subsets."""
        return None if not self.subsets else self.agreeing[i] == self.subsets


@dataclass(frozen=True)
class ConfigurationRuns:
    """The runs behind one column.

    Attributes
    ----------
    name : str
        The configuration (:data:`pastil.experiments.attribution.CONFIGURATIONS`).
    paths : tuple of Path
        Complete run files, its own and those borrowed from its base.
    total, done, failed, pending : int
        Runs its column stands for (own and borrowed) and their manifest statuses.
    borrowed : int
        Of ``total``, the runs read from the base's folder.
    run_time_s : float
        Sum of its own runs' wall times in the workers (the manifest's ``wall_s``): its measured compute.
    """

    name: str
    paths: tuple[Path, ...]
    total: int
    done: int
    failed: int
    pending: int
    borrowed: int
    run_time_s: float


def configuration_runs(out: str | Path, name: str) -> ConfigurationRuns | None:
    """The runs of configuration ``name`` in the attribution folder ``out``; None when it has no sweep there."""
    out = Path(out)
    own = mf.load(out / name)
    if own is None:
        return None
    entries = [(out / name, r) for r in own["runs"]]
    base = CONFIGURATIONS[name].base
    base_manifest = mf.load(out / base) if base is not None else None
    borrowed = []
    if base_manifest is not None:
        cells = {(r["task"], r["learner"], r["variant"]) for r in own["runs"]}
        borrowed = [(out / base, r) for r in base_manifest["runs"]
                    if (r["task"], r["learner"], r["variant"]) not in cells]
    entries += borrowed
    status = [r["status"] for _, r in entries]
    return ConfigurationRuns(
        name=name, paths=tuple(folder / r["file"] for folder, r in entries if r["status"] == mf.DONE),
        total=len(entries), done=status.count(mf.DONE), failed=status.count(mf.FAILED),
        pending=status.count(mf.PENDING), borrowed=len(borrowed),
        run_time_s=float(sum(r.get("wall_s", 0.0) for r in own["runs"])))


def jackknife(paths: Sequence[Path], claims: Sequence[str] = RUN_CLAIMS) -> tuple[list[claimsmod.Verdict], Stability]:
    """The verdicts of ``claims`` on the runs ``paths``, and their :class:`Stability`: each verdict decided again
    on the runs of every seed but one, for each seed (from the runs read once,
    :meth:`analysis.claims.Evidence.without_seed`)."""
    evidence = claimsmod.Evidence(paths)
    verdicts = claimsmod.decide(evidence, claims)
    seeds = evidence.seeds
    if len(seeds) < JACKKNIFE_MIN_SEEDS:
        return verdicts, Stability((0,) * len(verdicts), 0)
    agreeing = np.zeros(len(verdicts), dtype=int)
    for seed in seeds:
        subset = claimsmod.decide(evidence.without_seed(seed), claims)
        agreeing += [a.holds == b.holds for a, b in zip(verdicts, subset)]
    return verdicts, Stability(tuple(int(n) for n in agreeing), len(seeds))


def _claim_count(verdicts: Mapping[str, Sequence[claimsmod.Verdict]]) -> int:
    counts = {len(v) for v in verdicts.values()}
    if len(counts) > 1:
        raise ValueError(f"the configurations have different numbers of claims ({sorted(counts)}); "
                         "their rows cannot be matched")
    return counts.pop() if counts else 0


def changes(verdicts: Mapping[str, Sequence[claimsmod.Verdict]],
            bases: Mapping[str, str | None]) -> dict[str, list[str]]:
    """Per configuration, per claim: :data:`FLIP`, :data:`UNDECIDED` or ``""`` relative to its base.

    Parameters
    ----------
    verdicts : mapping of configuration name to list of Claim
        :func:`analysis.claims.check` of each configuration's runs (the same claims in the same order).
    bases : mapping of configuration name to base name or None
        A profile maps to None (and gets ``""`` everywhere), as does a configuration whose base is not in
        ``verdicts``.
    """
    n = _claim_count(verdicts)
    out = {}
    for name, claims in verdicts.items():
        base = bases.get(name)
        if base is None or base not in verdicts:
            out[name] = [""] * n
            continue
        row = []
        for mine, theirs in zip(claims, verdicts[base]):
            decided = (mine.holds is not None) + (theirs.holds is not None)
            row.append(FLIP if decided == 2 and mine.holds != theirs.holds else UNDECIDED if decided == 1 else "")
        out[name] = row
    return out


def _labels(verdicts: Mapping[str, Sequence[claimsmod.Verdict]]) -> list[str]:
    n = _claim_count(verdicts)
    first = next(iter(verdicts.values()), [])
    return [f"{first[i].claim.id}: {first[i].claim.text}" for i in range(n)]


def claims_table(verdicts: Mapping[str, Sequence[claimsmod.Verdict]], bases: Mapping[str, str | None],
                 stability: Mapping[str, Stability] | None = None) -> pd.DataFrame:
    """Claims × configurations: a ``claim`` column, one column of :data:`VERDICTS` per configuration (in the
    order of ``verdicts``), then ``flipped by``, ``robustly flipped by`` (the flips whose two verdicts are both
    stable, :class:`Stability`) and ``undecided by`` (configurations, ``"; "``-separated).

    See :func:`changes` for ``verdicts`` and ``bases``; without ``stability`` no flip is called robust.
    """
    change = changes(verdicts, bases)
    stability = stability or {}

    def robust(name: str, i: int) -> bool:
        sides = (name, bases[name])
        return all(side in stability and stability[side].stable(i) for side in sides)

    rows = []
    for i, label in enumerate(_labels(verdicts)):
        row = {"claim": label} | {name: VERDICTS[claims[i].holds] for name, claims in verdicts.items()}
        flips = [name for name in verdicts if change[name][i] == FLIP]
        row["flipped by"] = "; ".join(flips)
        row["robustly flipped by"] = "; ".join(name for name in flips if robust(name, i))
        row["undecided by"] = "; ".join(name for name in verdicts if change[name][i] == UNDECIDED)
        rows.append(row)
    return pd.DataFrame(rows, columns=["claim", *verdicts, "flipped by", "robustly flipped by", "undecided by"])


def stability_table(verdicts: Mapping[str, Sequence[claimsmod.Verdict]],
                    stability: Mapping[str, Stability]) -> pd.DataFrame:
    """Claims × configurations, each cell "k/n": k of the n leave-one-seed-out subsets reach that verdict ("–"
    under :data:`JACKKNIFE_MIN_SEEDS` seeds)."""
    def cell(s: Stability, i: int) -> str:
        return f"{s.agreeing[i]}/{s.subsets}" if s.subsets else "–"

    rows = [{"claim": label} | {name: cell(stability[name], i) for name in verdicts}
            for i, label in enumerate(_labels(verdicts))]
    return pd.DataFrame(rows, columns=["claim", *verdicts])


def evidence_table(verdicts: Mapping[str, Sequence[claimsmod.Verdict]]) -> pd.DataFrame:
    """Claims × configurations, each cell the evidence string of that verdict."""
    rows = [{"claim": label} | {name: claims[i].evidence for name, claims in verdicts.items()}
            for i, label in enumerate(_labels(verdicts))]
    return pd.DataFrame(rows, columns=["claim", *verdicts])


#: A verdict as the explanation table shows it.
MARKS = {"supported": "✔", "NOT supported": "✘", "not computable": "?"}


def explanation_table(table: pd.DataFrame, stability: Mapping[str, Stability]) -> pd.DataFrame | None:
    """Per claim, in words, what explains its verdicts: ``claim`` (its id), ``thesis profile``, ``default`` (✔, ✘
    or ?, with ° when some leave-one-seed-out subset reaches another verdict) and ``what explains it``.

    The words follow the two profiles' verdicts: held by both; failing only under the thesis profile (which of its
    ``thesis-`` configurations makes it hold there); holding only there (the ``default+`` configurations that
    explain it, or "the thesis profile as a whole" when none does, and the ``thesis-`` ones that undo it); failing
    under both ("unexplained" when no ``default+`` configuration makes it hold). A flip that is not robust
    (:func:`claims_table`) carries °; the configurations whose runs diverged are named last. None when ``table``
    lacks a profile's column.
    """
    if not {"default", "thesis"} <= set(table.columns):
        return None

    def mark(row, name: str) -> str:
        shaky = name in stability and stability[name].stable(row.name) is False
        return MARKS[row[name]] + ("°" if shaky else "")

    def listed(row, column: str) -> list[str]:
        return [name for name in row[column].split("; ") if name]

    def names(configurations: list[str], robust: set[str]) -> str:
        return " or ".join(f"`{f}`" + ("" if f in robust else "°") for f in configurations)

    rows = []
    for _, row in table.iterrows():
        flips, robust = listed(row, "flipped by"), set(listed(row, "robustly flipped by"))
        ours = [f for f in flips if CONFIGURATIONS[f].base == "default"]
        back = [f for f in flips if CONFIGURATIONS[f].base == "thesis"]

        held = {name: row[name] == "supported" for name in ("default", "thesis")}
        if held["default"] and held["thesis"]:
            parts = ["holds under both"]
        elif held["default"]:
            parts = ["fails only under the thesis profile; " + (f"{names(back, robust)} makes it hold" if back
                                                                 else "no single factor makes it hold there")]
        elif held["thesis"]:
            parts = [f"explained by **{names(ours, robust)}**, which makes it hold" if ours
                     else "the thesis profile as a whole: no `default+` configuration makes it hold"]
            parts += [f"{names(back, robust)} makes it fail"] if back else []
        else:
            parts = ["fails under both; " + (f"{names(ours, robust)} makes it hold" if ours
                                             else "**unexplained**: no `default+` configuration makes it hold")]
            parts += [f"{names(back, robust)} makes it hold"] if back else []
        undecided = listed(row, "undecided by")
        if undecided:
            parts.append(f"not computable under {', '.join(f'`{u}`' for u in undecided)} (runs diverged)")
        rows.append({"claim": row.claim.split(":")[0], "thesis profile": mark(row, "thesis"),
                     "default": mark(row, "default"), "what explains it": "; ".join(parts)})
    return pd.DataFrame(rows, columns=["claim", "thesis profile", "default", "what explains it"])


def robustness_table(table: pd.DataFrame, stability: Mapping[str, Stability] | None = None) -> pd.DataFrame | None:
    """Per run claim, whether its verdict under the thesis profile survives the values the thesis does not give.

    The swept values are the thesis profile's own and those of its silence configurations (a factor with
    ``silence``: ``thesis-friction``, ``thesis+rate-0.5ms``, ...) that ``table`` has. Columns: ``claim`` (its id),
    ``thesis profile`` (✔/✘/?, ° as :func:`explanation_table`), ``robustness`` ("holds at every swept value",
    "holds at none", or "holds at some: where it holds", with the values that could not be decided named) and
    ``values`` (how many were decided). None when the table has no silence configuration beside the thesis.
    """
    from pastil.config.profiles import FACTORS

    swept = [c for c in table.columns if c in CONFIGURATIONS and CONFIGURATIONS[c].base == "thesis"
             and FACTORS[CONFIGURATIONS[c].factor].silence]
    if "thesis" not in table.columns or not swept:
        return None
    columns = ["thesis", *swept]
    rows = []
    for i, row in table.iterrows():
        decided = [c for c in columns if row[c] != "not computable"]
        held = [c for c in decided if row[c] == "supported"]
        if decided and len(held) == len(decided):
            words = "holds at every swept value"
        elif not held:
            words = "holds at none"
        else:
            words = "holds at some: " + ", ".join(f"`{c}`" for c in held)
        undecided = [c for c in columns if c not in decided]
        if undecided:
            words += f" (not computable at {', '.join(f'`{c}`' for c in undecided)})"
        shaky = stability is not None and "thesis" in stability and stability["thesis"].stable(i) is False
        rows.append({"claim": row.claim.split(":")[0], "thesis profile": MARKS[row["thesis"]] + ("°" if shaky else ""),
                     "robustness": words, "values": f"{len(decided)} of {len(columns)}"})
    return pd.DataFrame(rows, columns=["claim", "thesis profile", "robustness", "values"])


def explanation_counts(explained: pd.DataFrame) -> str:
    """One line counting the claims of :func:`explanation_table` by the profiles' verdicts."""
    held = {name: explained[name].str.startswith("✔") for name in ("default", "thesis profile")}
    unexplained = explained["what explains it"].str.contains("unexplained", regex=False)
    both_fail = ~held["default"] & ~held["thesis profile"]
    return (f"Of the {len(explained)} run claims, {int((held['default'] & held['thesis profile']).sum())} hold under "
            f"both profiles, {int(both_fail.sum())} fail under both ({int((both_fail & unexplained).sum())} of "
            f"them unexplained), {int((held['thesis profile'] & ~held['default']).sum())} hold only under the thesis "
            f"profile and {int((held['default'] & ~held['thesis profile']).sum())} only under ours.")


def final_cost_table(runs: Mapping[str, ConfigurationRuns]) -> pd.DataFrame:
    """Final cost per configuration, task and learner over seeds: columns ``configuration, task, learner,
    n_seeds, final_cost`` (mean) and ``std`` (ddof = 1), in table, task and learner order."""
    frames = []
    for name, column in runs.items():
        if not column.paths:
            continue
        per_run = final_costs(list(column.paths))
        g = per_run.groupby(["task", "learner"])["total"]
        frames.append(pd.DataFrame({"n_seeds": g.size(), "final_cost": g.mean(), "std": g.std(ddof=1)})
                      .reset_index().assign(configuration=name))
    columns = ["configuration", "task", "learner", "n_seeds", "final_cost", "std"]
    if not frames:
        return pd.DataFrame(columns=columns)
    table = pd.concat(frames, ignore_index=True)[columns]
    order = {"configuration": list(runs), "task": list(TASKS), "learner": list(LEARNER_ORDER)}
    return table.sort_values(["configuration", "task", "learner"],
                             key=lambda s: s.map({v: i for i, v in enumerate(order[s.name])})).reset_index(drop=True)


def figure(table: pd.DataFrame, change: Mapping[str, Sequence[str]], out_dir: Path,
           name: str = "attribution", stability: Mapping[str, Stability] | None = None) -> list[Path]:
    """The claims × configurations grid: green supported, red not supported, grey not computable; a black frame
    around each verdict a factor flipped; hatched, a verdict that some leave-one-seed-out subset does not reach
    (``stability``). Saved as PNG and PDF (:func:`analysis.style.save`)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch, Rectangle

    style.setup()
    names = [c for c in table.columns if c not in ("claim", "flipped by", "robustly flipped by", "undecided by")]
    code = {"not computable": 0, "NOT supported": 1, "supported": 2}
    colours = ["#bdbdbd", "#d6604d", "#4dac26"]
    grid = np.array([[code[v] for v in table[n]] for n in names]).T
    # fixed margins in inches (claims on the left, rotated names below, the legend on the right), so that the
    # cells keep their size whatever the number of configurations
    cell, left, right, bottom, top = 0.45, 3.4, 1.9, 1.7, 0.5
    width, height = left + cell * len(names) + right, bottom + cell * len(table) + top
    fig = plt.figure(figsize=(width, height))
    ax = fig.add_axes((left / width, bottom / height, cell * len(names) / width, cell * len(table) / height))
    ax.imshow(grid, cmap=ListedColormap(colours), norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3), aspect="auto")
    for j, n in enumerate(names):
        for i, what in enumerate(change.get(n, ())):
            if what == FLIP:
                ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="black", linewidth=2.0))
        for i in range(len(table)):
            if stability and n in stability and stability[n].stable(i) is False:
                ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="white", linewidth=0.0,
                                       hatch="////"))
    for j, n in enumerate(names[1:], start=1):
        if CONFIGURATIONS[n].base is None:  # a profile starts the group of its one-factor configurations
            ax.axvline(j - 0.5, color="black", linewidth=1.0)
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", rotation_mode="anchor", fontsize=7)
    ax.set_yticks(range(len(table)), [textwrap.fill(t, 55) for t in table.claim], fontsize=6)
    ax.set_xticks(np.arange(len(names) + 1) - 0.5, minor=True)
    ax.set_yticks(np.arange(len(table) + 1) - 0.5, minor=True)
    ax.grid(False)
    ax.grid(which="minor", color="white", linewidth=1.0)
    ax.tick_params(which="minor", length=0)
    ax.legend(handles=[Patch(color=c, label=label) for label, c in zip(code, colours)]
              + [Patch(facecolor="none", edgecolor="black", linewidth=2.0, label="flipped from\nits profile"),
                 Patch(facecolor="#9e9e9e", edgecolor="white", hatch="////",
                       label="another verdict\nwith one seed\nleft out")],
              loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
    ax.set_title("The thesis's claims, one factor at a time", fontsize=9)
    return style.save(fig, out_dir, name)


def _runs_table(runs: Mapping[str, ConfigurationRuns]) -> pd.DataFrame:
    return pd.DataFrame([{"configuration": r.name, "what": CONFIGURATIONS[r.name].what, "runs": r.total,
                          "done": r.done, "failed": r.failed, "not run": r.pending,
                          "borrowed from its profile": r.borrowed, "run time (min, sum over its runs)":
                          r.run_time_s / 60.0} for r in runs.values()])


def _markdown(table: pd.DataFrame) -> str:
    # a factor's one line reads "ours | the thesis's": escaped, or it would split the pipe table's cell
    return markdown(table.apply(lambda c: c.map(lambda v: v.replace("|", "\\|") if isinstance(v, str) else v)))


def _wide_costs(costs: pd.DataFrame, names: Sequence[str]) -> pd.DataFrame:
    if costs.empty:
        return pd.DataFrame({"configuration": list(names)})
    costs = costs.assign(cell=costs.task + " " + costs.learner)
    cells = list(dict.fromkeys(costs.sort_values(["task", "learner"], key=lambda s: s.map(
        {v: i for i, v in enumerate(list(TASKS) if s.name == "task" else list(LEARNER_ORDER))})).cell))
    wide = costs.pivot(index="configuration", columns="cell", values="final_cost")
    return wide.reindex(index=list(names), columns=cells).reset_index()


def write_attribution(out: str | Path, configurations=None) -> list[Path]:
    """Write the attribution's tables and figure into ``out`` from the configurations' folders there.

    Parameters
    ----------
    out : path
        The attribution folder (``OUT/<configuration>/`` sweeps).
    configurations : str or iterable of str, optional
        The columns (see :func:`pastil.experiments.attribution.parse_configurations`, bases added); default every
        configuration with a folder in ``out``.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    pastil.errors.PastilError
        No configuration has a sweep folder in ``out``.
    ValueError
        An unknown configuration name.
    """
    out = Path(out)
    wanted = with_bases(parse_configurations(configurations)) if configurations is not None else tuple(CONFIGURATIONS)
    runs = {name: r for name in wanted if (r := configuration_runs(out, name)) is not None}
    if not runs:
        raise PastilError(f"no configuration of the attribution has a sweep folder in {out}; "
                          "run `pastil attribution` first")
    absent = [n for n in wanted if n not in runs and configurations is not None]
    if absent:
        print(f"attribution: no folder yet for {', '.join(absent)}; left out")
    verdicts, stability = {}, {}
    for name, r in runs.items():
        verdicts[name], stability[name] = jackknife(list(r.paths))
    bases = {name: CONFIGURATIONS[name].base for name in runs}
    table, change = claims_table(verdicts, bases, stability), changes(verdicts, bases)
    evidence, stable = evidence_table(verdicts), stability_table(verdicts, stability)
    explained = explanation_table(table, stability)
    robust = robustness_table(table, stability)
    costs = final_cost_table(runs)

    written = [out / "attribution.csv", out / "attribution_evidence.csv", out / "attribution_stability.csv",
               out / "final_costs.csv"]
    write_file(written[0], table.to_csv(index=False))
    write_file(written[1], evidence.to_csv(index=False))
    write_file(written[2], stable.to_csv(index=False))
    # every digit, as analysis.tables: the CSV is for further analysis, the Markdown for reading
    write_file(written[3], costs.to_csv(index=False, float_format="%.17g"))
    text = ["# Attribution: the thesis's claims under one factor at a time", "",
            "A factor *flips* a claim when its configuration's verdict differs from its profile's (both decided); "
            "*undecided by* names those where only one of the two could be checked. A flip is *robust* when both "
            "verdicts are reached again with any one seed left out (the jackknife below). Evidence of every "
            "verdict: `attribution_evidence.csv`.", "", _markdown(table),
            *([] if explained is None else [
                "## What explains each verdict", "",
                "✔ supported, ✘ not supported, ? not computable; ° a verdict, or a flip with a verdict, that some "
                "leave-one-seed-out subset does not reach.", "", _markdown(explained), explanation_counts(explained),
                ""]),
            *([] if robust is None else [
                "## Robustness under the thesis profile: the values the thesis does not give", "",
                "The thesis profile's verdict at its own values and at each swept value of a silence (friction, "
                "rate, pydmps's dt, the loop's timing); a claim holds under the thesis profile only if it holds at "
                "every one.", "", _markdown(robust), ""]),
            "## Stability: how many leave-one-seed-out subsets reach each verdict", "",
            f"k/n: k of the n subsets (one seed left out each) reach the verdict on all seeds; – under "
            f"{JACKKNIFE_MIN_SEEDS} seeds.", "", _markdown(stable),
            "## Final cost, mean over seeds (per-seed spread in `final_costs.csv`)", "",
            _markdown(_wide_costs(costs, list(runs))),
            "## Configurations and their runs", "",
            "Borrowed runs are the cells the factor leaves unchanged, read from the profile's folder.", "",
            _markdown(_runs_table(runs))]
    written.append(out / "attribution.md")
    write_file(written[-1], "\n".join(text))
    return written + figure(table, change, out, stability=stability)
