"""Benchmark suites (one module per suite): build problems, run methods, write JSON + PNG.

No algorithm code lives here; every suite writes the report format of
:func:`graspds.bench.report.write_report`.
"""
