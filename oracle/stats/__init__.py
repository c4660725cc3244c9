"""The statistics core: multiple-testing corrections, Welch tests, one-sample tests against closed
forms, chi-square, the three-level image test and its sequential looks; it imports nothing of the
project (the replicate seeds and result type are engines.replicates)."""
