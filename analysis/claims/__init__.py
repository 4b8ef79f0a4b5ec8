"""The scorecard: every qualitative claim of chapter 5 and Appendices B-C, decided from the run and study files.

Each claim is a small function registered with its thesis text, its section and its one-line test
(:mod:`analysis.claims.registry`); the modules register them in the order of the thesis. Nothing about our results
is written here: every verdict is computed from the files each time, and a claim whose data is missing is "not
computable", with the runs it needs named, never "supported".

Examples
--------
>>> from analysis.claims import evaluate, report
>>> print(report(evaluate(run_paths, studies="data/studies")))       # doctest: +SKIP
"""

from analysis.claims import ablations, appendix, lift, push, reuse  # noqa: F401  (they register their claims)
from analysis.claims.evidence import Evidence, NotComputable
from analysis.claims.registry import (
    ALPHA,
    CLAIMS,
    GROUPS,
    NOT_COMPUTABLE,
    NOT_SUPPORTED,
    SUPPORTED,
    Claim,
    Verdict,
    decide,
    evaluate,
    report,
    table,
    write_scorecard,
)

__all__ = ["ALPHA", "CLAIMS", "GROUPS", "NOT_COMPUTABLE", "NOT_SUPPORTED", "SUPPORTED", "Claim", "Verdict", "Evidence",
           "NotComputable", "decide", "evaluate", "report", "table", "write_scorecard"]
