"""The on-disk VkPipelineCache: written after a pipeline is created, read by the next context.
(lavapipe stores only the 32-byte header: it caches no compiled pipeline; GPUs do.)"""

from __future__ import annotations

from tests.helpers.vulkan import small_settings
from vulkan_pt.renderer import PassOptions, Renderer, open_context, pipeline_cache_file


def test_the_cache_file_is_written_and_read_back(tmp_path, monkeypatch, cornell):
    monkeypatch.setenv("VPT_CACHE_DIR", str(tmp_path))
    scene, manifest = cornell
    ctx = open_context()
    path = pipeline_cache_file(ctx)
    assert path.is_relative_to(tmp_path) and not path.exists()
    r = Renderer(scene, small_settings(manifest, 8, 8), PassOptions(), context=ctx)
    r.render(1)
    assert path.stat().st_size >= 32  # at least the header the spec requires
    again = open_context()
    assert again.pipeline_cache_loaded_bytes == path.stat().st_size
    assert open_context(pipeline_cache=False).pipeline_cache_loaded_bytes == 0
