"""Cross-cutting support for every stage: safe file output and small performance helpers."""
