"""The hang guard of tests that render full-budget verdicts (marker ``verdict``).

pytest-timeout's default (pyproject: 900 s) is sized for a quiet machine. A test that renders
full-budget verdicts (references from an empty cache, a whole corpus) takes a large share of it
alone and several times it beside other renders on 2 cores, where that guard failed verdicts
that pass. Speed is measured by the benchmarks, never by a test's wall clock."""

VERDICT_TIMEOUT_S = 4 * 3600
