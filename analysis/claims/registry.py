"""The registry of claims: each a small function of the data, with its thesis text, its section and its test.

A claim function takes an :class:`~analysis.claims.evidence.Evidence` and returns ``(holds, numbers)``: whether the
test stated in its registration passed, and the numbers it decided on. It raises
:class:`~analysis.claims.evidence.NotComputable` when its data is missing. :func:`evaluate` runs the claims in
registration order (the order of chapter 5, then the appendices) and returns one :class:`Verdict` each.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping

import numpy as np
import pandas as pd
from scipy import stats

from analysis.claims.evidence import Evidence, NotComputable
from pastil._util.writing import write_file

__all__ = ["SUPPORTED", "NOT_SUPPORTED", "NOT_COMPUTABLE", "ALPHA", "GROUPS", "Claim", "Verdict", "CLAIMS", "register",
           "evaluate", "report", "table", "write_scorecard", "welch_p"]

SUPPORTED, NOT_SUPPORTED, NOT_COMPUTABLE = "supported", "not supported", "not computable"
#: Significance level of the thesis's tests ("with a 95% confidence bound", 5.1.2).
ALPHA = 0.05

ClaimFunction = Callable[[Evidence], "tuple[bool, dict[str, float]]"]


@dataclass(frozen=True)
class Claim:
    """One qualitative claim of the thesis.

    Attributes
    ----------
    id : str
        Stable short name (``push-lowest``), the row key of the attribution table.
    group : str
        The part of the scorecard it belongs to, e.g. ``Push (5.1)``.
    section : str
        Where the thesis says it, e.g. ``5.1.2``.
    text : str
        The claim in the thesis's words (quoted where a sentence says it).
    test : str
        The test on our data, in one line, with its threshold.
    function : callable
        Evidence -> (holds, numbers).
    """

    id: str
    group: str
    section: str
    text: str
    test: str
    function: ClaimFunction = field(repr=False)


@dataclass(frozen=True)
class Verdict:
    """A claim decided on one configuration's data: its status, the numbers used, or why it could not be decided."""

    claim: Claim
    status: str
    numbers: Mapping[str, float] = field(default_factory=dict)
    reason: str = ""

    @property
    def holds(self) -> bool | None:
        """True (supported), False (not supported) or None (not computable)."""
        return {SUPPORTED: True, NOT_SUPPORTED: False}.get(self.status)

    @property
    def text(self) -> str:
        return self.claim.text

    @property
    def evidence(self) -> str:
        """The numbers, or the reason it is not computable, in one line."""
        if self.status == NOT_COMPUTABLE:
            return self.reason
        return ", ".join(f"{k} {_number(v)}" for k, v in self.numbers.items())

    def line(self) -> str:
        return f"[{self.status}] {self.claim.text} ({self.claim.section}). Test: {self.claim.test}. {self.evidence}"


def _number(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.4g}"


#: The scorecard's parts, in the thesis's order: claims are reported part by part, each part's in its module's order.
GROUPS = ("Push (5.1)", "Lift (5.2)", "Policy Reuse Push (5.3)", "Ablations (5.3.3)", "Appendix B", "Appendix C")
#: Every claim by id, in the order of :data:`GROUPS`.
CLAIMS: dict[str, Claim] = {}


def register(group: str) -> Callable:
    """``@register(group)(id, section, text, test)`` over a claim function adds it to :data:`CLAIMS`."""
    if group not in GROUPS:
        raise ValueError(f"unknown group {group!r}; expected one of: {', '.join(GROUPS)}")

    def claim(id: str, section: str, text: str, test: str) -> Callable[[ClaimFunction], ClaimFunction]:
        def add(function: ClaimFunction) -> ClaimFunction:
            if id in CLAIMS:
                raise ValueError(f"claim {id!r} is registered twice")
            CLAIMS[id] = Claim(id, group, section, text, test, function)
            ordered = sorted(CLAIMS.values(), key=lambda c: GROUPS.index(c.group))  # stable within a group
            CLAIMS.clear()
            CLAIMS.update((c.id, c) for c in ordered)
            return function
        return add
    return claim


def evaluate(runs: Iterable = (), studies=None, claims: Iterable[str] | None = None) -> list[Verdict]:
    """Decide every registered claim (or those of ``claims``, by id) on one configuration's runs and the studies.

    Parameters
    ----------
    runs : iterable of path
        Complete run files of one configuration.
    studies : path or mapping, optional
        The studies' folder or files (:class:`~analysis.claims.evidence.Evidence`).
    """
    return decide(Evidence(runs, studies), claims)


def decide(evidence: Evidence, claims: Iterable[str] | None = None) -> list[Verdict]:
    """Decide every registered claim (or those of ``claims``, by id) on ``evidence`` already gathered, e.g. a subset
    of it (:meth:`~analysis.claims.evidence.Evidence.without_seed`)."""
    verdicts = []
    for cid in (CLAIMS if claims is None else claims):
        claim = CLAIMS[cid]
        try:
            holds, numbers = claim.function(evidence)
        except NotComputable as exc:
            verdicts.append(Verdict(claim, NOT_COMPUTABLE, reason=str(exc)))
            continue
        verdicts.append(Verdict(claim, SUPPORTED if holds else NOT_SUPPORTED, dict(numbers)))
    return verdicts


def report(verdicts: Iterable[Verdict]) -> str:
    """The scorecard as text: claims grouped by the thesis's sections, a count per status at the end."""
    lines, group = [], None
    verdicts = list(verdicts)
    for v in verdicts:
        if v.claim.group != group:
            group = v.claim.group
            lines.append(f"{group}:")
        lines.append(f"  {v.line()}")
    counts = {s: sum(v.status == s for v in verdicts) for s in (SUPPORTED, NOT_SUPPORTED, NOT_COMPUTABLE)}
    lines.append(", ".join(f"{n} {s}" for s, n in counts.items()))
    return "\n".join(lines)


def table(verdicts: Iterable[Verdict]) -> pd.DataFrame:
    """The scorecard as a table: one row per claim (id, group, section, claim, test, status, evidence)."""
    return pd.DataFrame([{"id": v.claim.id, "group": v.claim.group, "section": v.claim.section, "claim": v.claim.text,
                          "test": v.claim.test, "status": v.status, "evidence": v.evidence} for v in verdicts],
                        columns=["id", "group", "section", "claim", "test", "status", "evidence"])


def write_scorecard(verdicts: Iterable[Verdict], out_dir) -> list[Path]:
    """Write ``scorecard.csv`` and ``scorecard.md`` (:func:`table`) into ``out_dir``; return their paths."""
    from analysis.tables import markdown

    out_dir = Path(out_dir)
    scorecard = table(verdicts)
    write_file(out_dir / "scorecard.csv", scorecard.to_csv(index=False))
    escaped = scorecard.apply(lambda c: c.map(lambda v: v.replace("|", "\\|") if isinstance(v, str) else v))
    write_file(out_dir / "scorecard.md", markdown(escaped.drop(columns="group")))
    return [out_dir / "scorecard.csv", out_dir / "scorecard.md"]


def welch_p(x, y) -> float:
    """Two-sided p-value of Welch's t-test (as Tables 5.1-5.3 in :mod:`analysis.tables`); NaN without spread.

    Each group is its own seeds: a NaN (a seed one learner lacks, such as an unstable run recorded as a failure)
    is left out, as the tables' groups leave it out, rather than making the p-value NaN.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    x, y = x[~np.isnan(x)], y[~np.isnan(y)]
    if len(x) < 2 or len(y) < 2:
        raise NotComputable("needs at least 2 seeds of each learner for a t-test")
    if x.std() == 0 and y.std() == 0:
        return float("nan")
    return float(stats.ttest_ind(x, y, equal_var=False).pvalue)
