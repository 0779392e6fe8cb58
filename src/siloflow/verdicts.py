"""The rules that turn a measured statistic into a verdict on a claim of the paper: agrees,
differs or not resolved.  Every claim of the reproduction table (siloflow.claims) uses one of
them, the same for the default campaign and for the ten points.

Each rule has a tolerance (what the paper states, or 0 where it states none) and a resolution:
the largest standard error at which the comparison still separates the alternatives the row is
about.  A measurement whose error exceeds the resolution cannot say "agrees": it is "not
resolved" unless it already differs beyond its error.

- ``value_rule``: a value against the paper's.  pull = max(|x - p| - tol, 0) / sigma; differs
  when pull > 2, else not resolved when sigma > resolution, else agrees.
- ``positive_rule``: a quantity the paper says is positive (a rise, a larger range).  Agrees
  when x > 2 sigma; else not resolved when sigma > resolution; else differs.
- ``same_rule``: values the paper says are the same (within a tolerance).  The largest
  pairwise pull beyond the tolerance, against the two-sided 95.45 % level corrected for the
  number of pairs (Bonferroni: 2.0 for one pair, 2.84 for the ten pairs of five values); differs
  above it, else not resolved when the median pair error exceeds the resolution, else agrees.
- ``different_rule``: values the paper says differ.  Agrees when the largest pairwise pull
  exceeds the same level; else not resolved when the median pair error exceeds the
  resolution; else differs.
- ``bound_rule``: a ratio the paper's claim bounds (x <= limit); differs above, agrees below;
  not resolved without a value.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

AGREES, DIFFERS, NOT_RESOLVED = "agrees", "differs", "not resolved"
VERDICTS = (AGREES, DIFFERS, NOT_RESOLVED)

#: pulls up to this many standard errors count as agreement (two-sided 95.45 %)
MAX_PULL = 2.0
#: the two-sided tail probability of MAX_PULL, shared out over the pairs of a same/different rule
TAIL = float(2 * stats.norm.sf(MAX_PULL))


@dataclass(frozen=True)
class Outcome:
    """A rule's verdict (one of VERDICTS) and the statistic it was decided on, as text
    ('pull +0.3', 'largest pair pull 1.2 of 2.84')."""
    verdict: str
    statistic: str

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r}: one of {VERDICTS}")


def _finite(*xs) -> bool:
    return all(x is not None and np.isfinite(x) for x in xs)


def pair_level(n_pairs: int) -> float:
    """The pull that one of ``n_pairs`` independent pairs exceeds by chance with the two-sided
    probability TAIL of MAX_PULL (Bonferroni): 2.0 for one pair."""
    if n_pairs < 1:
        raise ValueError(f"n_pairs = {n_pairs}: need at least one pair")
    return float(stats.norm.isf(TAIL / 2 / n_pairs))


def value_rule(value, error, paper, tolerance=0.0, resolution=math.inf, ratio=True) -> Outcome | None:
    """``value`` +- ``error`` against ``paper`` +- ``tolerance`` (module doc), the ratio value /
    paper shown if ``ratio``; None without a finite value and error."""
    if not _finite(value, error, paper) or error <= 0:
        return None
    excess = max(abs(value - paper) - tolerance, 0.0)
    pull = math.copysign(excess / error, value - paper)
    text = f"pull {pull:+.1f}" + (f", ratio {value / paper:.3f}" if ratio and paper else "")
    if abs(pull) > MAX_PULL:
        return Outcome(DIFFERS, text)
    if error > resolution:
        return Outcome(NOT_RESOLVED, text + f"; error {error:.2g} > {resolution:g}")
    return Outcome(AGREES, text)


def positive_rule(value, error, resolution=math.inf) -> Outcome | None:
    """``value`` +- ``error`` claimed positive (module doc); None without a finite value and
    error."""
    if not _finite(value, error) or error <= 0:
        return None
    pull = value / error
    text = f"{pull:+.1f} sigma"
    if pull > MAX_PULL:
        return Outcome(AGREES, text)
    if error > resolution:
        return Outcome(NOT_RESOLVED, text + f"; error {error:.2g} > {resolution:g}")
    return Outcome(DIFFERS, text)


def pair_pulls(values, errors, tolerance=0.0, relative=False):
    """(largest pull, median pair error, number of pairs) over every pair of the finite
    ``values`` with ``errors``: pull = max(|x_i - x_j| - tol, 0) / hypot(e_i, e_j), where tol
    is ``tolerance`` (times the pair's mean value if ``relative``); the median pair error is
    relative to the pair's mean value if ``relative``.  None with fewer than two values."""
    v, e = np.asarray(values, float), np.asarray(errors, float)
    ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    v, e = v[ok], e[ok]
    if v.size < 2:
        return None
    pulls, errs = [], []
    for i, j in itertools.combinations(range(v.size), 2):
        scale = 0.5 * abs(v[i] + v[j]) if relative else 1.0
        err = math.hypot(e[i], e[j])
        pulls.append(max(abs(v[i] - v[j]) - tolerance * scale, 0.0) / err)
        errs.append(err / scale)
    return max(pulls), float(np.median(errs)), len(pulls)


def _pair_rule(groups, tolerance, resolution, relative, above: str, below: str) -> Outcome | None:
    """The same and different rules: the largest pairwise pull over every group against the
    level for all their pairs gives ``above`` beyond it, else NOT_RESOLVED where the median
    pair error exceeds ``resolution``, else ``below``."""
    res = [p for p in (pair_pulls(v, e, tolerance, relative) for v, e in groups) if p is not None]
    if not res:
        return None
    n = sum(p[2] for p in res)
    largest, level, med = max(p[0] for p in res), pair_level(n), float(np.median([p[1] for p in res]))
    text = f"largest pair pull {largest:.1f} of {level:.2f} ({'1 pair' if n == 1 else f'{n} pairs'})"
    if largest > level:
        return Outcome(above, text)
    if med > resolution:
        return Outcome(NOT_RESOLVED, text + f"; pair error {med:.2g}{' (relative)' if relative else ''} > "
                                            f"{resolution:g}")
    return Outcome(below, text)


def same_rule(groups, tolerance=0.0, resolution=math.inf, relative=False) -> Outcome | None:
    """Values the paper says are the same (module doc).  ``groups``: a list of (values,
    errors), each compared within itself (e.g. one group per orifice radius); the level counts
    the pairs of every group.  None without a group of two values."""
    return _pair_rule(groups, tolerance, resolution, relative, DIFFERS, AGREES)


def different_rule(groups, resolution=math.inf) -> Outcome | None:
    """Values the paper says differ (module doc); ``groups`` as for ``same_rule``."""
    return _pair_rule(groups, 0.0, resolution, False, AGREES, DIFFERS)


def bound_rule(value, limit, what="") -> Outcome | None:
    """``value`` <= ``limit`` (module doc); None without a finite value and limit."""
    if not _finite(value, limit):
        return None
    text = f"{what}{value:.2f} of {limit:g}"
    return Outcome(AGREES if value <= limit else DIFFERS, text)


def worst(outcomes, statistic=None) -> Outcome | None:
    """The row's outcome over several sub-tests (e.g. every orifice radius): differs if any
    differs, else not resolved if any is, else agrees; its statistic ``statistic`` or the
    sub-tests' joined.  None where no sub-test has an outcome."""
    outs = [o for o in outcomes if o is not None]
    if not outs:
        return None
    verdict = next(v for v in (DIFFERS, NOT_RESOLVED, AGREES) if any(o.verdict == v for o in outs))
    return Outcome(verdict, statistic or "; ".join(o.statistic for o in outs))


__all__ = ["AGREES", "DIFFERS", "NOT_RESOLVED", "VERDICTS", "MAX_PULL", "TAIL", "Outcome", "pair_level",
           "value_rule", "positive_rule", "pair_pulls", "same_rule", "different_rule", "bound_rule", "worst"]
