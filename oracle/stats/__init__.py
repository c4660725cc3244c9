"""The statistics core: replicate seeds and moments, the one replicate-result type both renderers
return, multiple-testing corrections, Welch tests, chi-square and the three-level image test; it
imports nothing of the project."""
