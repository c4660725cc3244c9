"""The `vpt` command line: one module per command, each calling the layers below."""
