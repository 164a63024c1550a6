"""The benchmarks behind ``sadsl bench``: the RL backend's speed, one run, a whole sweep."""

__all__: list[str] = []
