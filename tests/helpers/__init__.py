"""Helpers shared by the tests: paths of the checkout, scene builders, the hostile-input table.
Imported as ``tests.helpers.<module>`` from every test; no test imports another test's module."""
