"""The image verdict: `vpt validate` (an engine's replicates against Mitsuba's, sequentially, over
executor jobs), its A/A calibration, the defect catalogue run through it, the cross-device check and
the coverage table of what the corpus reaches."""
