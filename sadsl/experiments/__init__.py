"""Experiments: one training run, sweeps of runs, their analysis, and the benchmarks."""

__all__: list[str] = []
