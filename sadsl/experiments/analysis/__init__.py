"""A sweep's analysis: aggregate, metrics, statistics, claims, verdicts, summary, plots."""

__all__: list[str] = []
