"""Verdicts: validate (image level), calibrate (A/A), mutants (the defect catalogue)."""
