"""Checks of the shared loader against answers neither renderer computes: the Rosetta scenes against
their closed forms, the loader's decoded values, a second glTF decode, and the loader's defect
catalogue run in a process of its own."""
