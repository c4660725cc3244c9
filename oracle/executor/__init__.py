"""Where the verdict's replicates are rendered: jobs of (scene, renderer, replicate range), run in
this process (the default) or on a Dask distributed cluster, streamed back as they finish and
assembled into the same replicate results bit for bit."""
