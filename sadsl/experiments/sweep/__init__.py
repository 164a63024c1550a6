"""The sweep: its plan, driver, resume, workers and executors (local pool, Dask)."""

__all__: list[str] = []
