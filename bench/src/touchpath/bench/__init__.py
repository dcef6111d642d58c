"""Benchmarks (``touchpath bench ...``), their data (``bench_data/``) and plots.

Not shipped in the service images: installed by ``make setup`` (the touchpath-bench workspace
member) for development and for reproducing docs/results.md.
"""
