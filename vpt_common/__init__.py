"""Utilities every layer may import (scene input, both renderers, the oracle): write-then-rename
output files, the cache folder's root, OpenEXR reading, the lat-long environment mapping, the
project's package list and the input-error type they raise. This package imports no other package
of the project, so nothing it holds has to be written twice to respect the layering."""
