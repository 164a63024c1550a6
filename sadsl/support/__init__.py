"""Cross-cutting support for every stage: safe file output and small performance helpers."""

__all__: list[str] = []
