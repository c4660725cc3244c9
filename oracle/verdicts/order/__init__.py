"""The fail-fast order of `vpt validate --fail-fast`: the scenes' order and the shader checks'
order, each generated from measured runs, and their merged sequence."""
