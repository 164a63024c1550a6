"""Experiments: sweeps of training runs, their reports, plots and progress display."""
