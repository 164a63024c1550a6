"""Verdicts computed, not written: each claim of :mod:`.claims` decided per configuration
from the seed-level statistics (:mod:`.seedstats`, 95% bootstrap intervals over seeds).

A verdict is ``holds`` when the interval supports the claim, ``fails`` when it supports
the opposite, ``inconclusive`` when it does neither, and ``not run`` when the sweep has
no runs of a method the claim names:

* *a beats b*: P(a > b) on the metric; holds when its interval's lower bound exceeds
  0.5, fails when its upper bound is below 0.5.
* *a reaches level·p* sooner than all others*: *a beats x* on the episodes to level·p*
  (fewer is better, never counts as infinitely many) for every other method x; holds
  when it holds against each, fails when some x beats a.
* *a ≈ b*: the interval of mean(a) - mean(b) on the metric, paired by seed when both
  ran the same seeds (:func:`.seedstats.aligned`); holds when it contains 0 and lies
  within ±margin (so it is at most 2·margin wide), fails when it excludes 0.
* *a learns nothing*: the interval of a's mean final exact acceptance; holds when its
  upper bound is below below·p*, fails when its lower bound is at least below·p*.
* *a learns*: holds when that lower bound is at least at_least·p*, fails when the upper
  bound is below at_least·p*.
* *a varies more than b*: the interval of std(a) - std(b) of the final exact
  acceptance (paired as above); holds above 0, fails below 0.
* *a reaches level·p* sooner in configuration C than in B* (across configurations,
  e.g. counterfactual updates against none, docs/counterfactual.md): P(a in C sooner
  than a in B) on the episodes to level·p*, as *a beats b*; decided once, shown under C.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from . import statistics as stats
from .claims import Claim
from .seedstats import Analysis, aligned, oriented

__all__ = ["VERDICTS", "Verdict", "evaluate_claims"]

VERDICTS = ("holds", "fails", "inconclusive", "not run")


@dataclass(frozen=True)
class Verdict:
    claim: Claim
    configuration: str
    verdict: str
    evidence: str  # the deciding statistic(s), e.g. "P(a > b) = 0.98 [0.93, 1.00]"
    statistics: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.claim.to_dict(),
            "comparison": self.claim.comparison(),
            "configuration": self.configuration,
            "verdict": self.verdict,
            "evidence": self.evidence,
            "statistics": self.statistics,
        }


def _fmt(e: stats.Estimate) -> str:
    return f"{e.value:.3f} [{e.lo:.3f}, {e.hi:.3f}]"


def _side(e: stats.Estimate, threshold: float) -> str:
    """holds when the interval lies above the threshold, fails when it lies below it
    (nan bounds: inconclusive)."""
    if e.lo > threshold:
        return "holds"
    if e.hi < threshold:
        return "fails"
    return "inconclusive"


def _sided(
    claim: Claim,
    config: str,
    e: stats.Estimate,
    threshold: float,
    evidence: str,
    statistics: dict[str, Any],
) -> Verdict:
    """The verdict of a claim decided by the side of ``threshold`` the interval lies on."""
    return Verdict(claim, config, _side(e, threshold), evidence, statistics)


def _improvement(
    analysis: Analysis, claim: Claim, config: str, a: str, b: str, metric: str
) -> stats.Estimate:
    sa = analysis.summary(claim.task, a, config)
    sb = analysis.summary(claim.task, b, config)
    assert sa is not None and sb is not None
    rng = stats.generator(claim.task, config, a, b, metric, "claim-poi")
    return stats.probability_of_improvement(oriented(sa, metric), oriented(sb, metric), rng)


def _across(analysis: Analysis, claim: Claim) -> Verdict:
    """A ``sooner_in`` claim: method a in two configurations."""
    task, config, base = claim.task, str(claim.configuration), str(claim.baseline)
    sa, sb = analysis.summary(task, claim.a, config), analysis.summary(task, claim.a, base)
    missing = [c for c, s in ((config, sa), (base, sb)) if s is None]
    if missing:
        return Verdict(claim, config, "not run", f"no runs of {claim.a} in {', '.join(missing)}")
    assert sa is not None and sb is not None
    metric = f"episodes_to_{claim.level:g}"
    rng = stats.generator(task, config, base, claim.a, metric, "claim-across")
    e = stats.probability_of_improvement(oriented(sa, metric), oriented(sb, metric), rng)
    evidence = f"P({config} sooner than {base}) = {_fmt(e)}"
    return _sided(
        claim,
        config,
        e,
        0.5,
        evidence,
        {"metric": metric, "probability_of_improvement": e.to_dict()},
    )


def _decide(analysis: Analysis, claim: Claim, config: str) -> Verdict:
    task = claim.task
    names = [claim.a] + ([claim.b] if claim.b else [])
    missing = [m for m in names if analysis.summary(task, m, config) is None]
    if missing:
        return Verdict(claim, config, "not run", f"no runs of {', '.join(missing)}")
    sa = analysis.groups[task, claim.a, config]
    p_star = sa.summary.p_star
    match claim.kind:
        case "beats":
            assert claim.b is not None
            e = _improvement(analysis, claim, config, claim.a, claim.b, claim.metric)
            evidence = f"P({claim.a} > {claim.b}) = {_fmt(e)}"
            return _sided(
                claim, config, e, 0.5, evidence, {"probability_of_improvement": e.to_dict()}
            )
        case "sooner":
            metric = f"episodes_to_{claim.level:g}"
            others = [m for m in analysis.methods(task, config) if m != claim.a]
            if not others:
                return Verdict(claim, config, "not run", "no other method")
            found = {m: _improvement(analysis, claim, config, claim.a, m, metric) for m in others}
            sides = [_side(e, 0.5) for e in found.values()]
            verdict = (
                "holds"
                if all(s == "holds" for s in sides)
                else "fails"
                if "fails" in sides
                else "inconclusive"
            )
            evidence = "; ".join(f"P(sooner than {m}) = {_fmt(e)}" for m, e in found.items())
            return Verdict(
                claim,
                config,
                verdict,
                evidence,
                {
                    "metric": metric,
                    "probability_of_improvement": {m: e.to_dict() for m, e in found.items()},
                },
            )
        case "equal":
            assert claim.b is not None
            sb = analysis.groups[task, claim.b, config]
            x, y, paired = aligned(sa.summary, sb.summary, claim.metric)
            rng = stats.generator(task, config, claim.a, claim.b, claim.metric, "claim-diff")
            d = stats.difference(x, y, rng, paired=paired)
            if d.lo > 0 or d.hi < 0:
                verdict = "fails"
            elif -claim.margin <= d.lo and d.hi <= claim.margin:
                verdict = "holds"
            else:
                verdict = "inconclusive"
            return Verdict(
                claim,
                config,
                verdict,
                f"mean({claim.a}) - mean({claim.b}) = {_fmt(d)}, margin ±{claim.margin:g}",
                {"mean_difference": d.to_dict()},
            )
        case "nothing" | "learns":
            e = sa.final
            bound = (claim.below if claim.kind == "nothing" else claim.at_least) * p_star
            below, above = e.hi < bound, e.lo >= bound  # nan bounds: neither
            if claim.kind == "nothing":
                side = "holds" if below else "fails" if above else "inconclusive"
            else:
                side = "holds" if above else "fails" if below else "inconclusive"
            return Verdict(
                claim,
                config,
                side,
                f"mean final {claim.a} = {_fmt(e)}, bound {bound:.3f}",
                {"final_exact": e.to_dict(), "bound": bound},
            )
        case _:
            assert claim.b is not None
            sb = analysis.groups[task, claim.b, config]
            x, y, paired = aligned(sa.summary, sb.summary)
            rng = stats.generator(task, config, claim.a, claim.b, "claim-std")
            d = stats.difference(x, y, rng, of="std", paired=paired)
            evidence = f"std({claim.a}) - std({claim.b}) = {_fmt(d)}"
            return _sided(claim, config, d, 0.0, evidence, {"std_difference": d.to_dict()})


def evaluate_claims(claims: tuple[Claim, ...], analysis: Analysis) -> list[Verdict]:
    """Every claim about a task of the sweep, once per configuration the task was run in."""
    out = []
    for claim in claims:
        if claim.kind == "sooner_in":
            if analysis.report.configurations(claim.task):  # the task was run
                out.append(_across(analysis, claim))
            continue
        for config in analysis.report.configurations(claim.task):
            out.append(_decide(analysis, claim, config))
    return out
