"""The printed tables of `vpt bench --compare` (the JSON holds every figure; these are a view)."""

from __future__ import annotations

from typing import Any


def _m(x: float | None) -> str:
    return "-" if x is None else f"{x / 1e6:.2f}"


def _f(x: float | None, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _rows(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    line = lambda r: "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True))  # noqa: E731
    return "\n".join([line(header), line(["-" * w for w in widths]), *map(line, rows)])


def throughput_table(scenes: list[dict[str, Any]]) -> str:
    header = ["scene", "VK Mpath/s", "MI Mpath/s", "VK/MI", "per round", "VK/before",
              "VK Mray/s",
              "bare Mray/s", "PT/bare", "t_eq VK s", "t_eq MI s", "VK MiB", "MI MiB"]
    rows = []
    for s in scenes:
        vk, mi, bare = s["sides"]["vulkan"], s["sides"]["mitsuba"], s["sides"].get("bare")
        ra = s["ratios"]
        rows.append([
            s["name"], _m(vk["paths_per_second"]), _m(mi["paths_per_second"]),
            _f(ra["paths_per_second_vulkan_over_mitsuba"]),
            "/".join(_f(x) for x in ra["per_round_paths_per_second_vulkan_over_mitsuba"]),
            _f(ra.get("paths_per_second_vulkan_over_baseline")),
            _m(vk["rays_per_second"]), _m(bare["rays_per_second"]) if bare else "-",
            _f(ra.get("rays_per_second_pt_over_bare")),
            _f(vk["equal_error"]["time_to_target_s"], ".1f"),
            _f(mi["equal_error"]["time_to_target_s"], ".1f"),
            f"{vk['memory']['peak_rss_bytes'] / 2**20:.0f}",
            f"{mi['memory']['peak_rss_bytes'] / 2**20:.0f}"])
    return _rows(header, rows)


def one_time_table(scenes: list[dict[str, Any]]) -> str:
    header = ["scene", "shaders s", "upload s", "BLAS s", "order s", "pipeline s",
              "MI load s", "MI JIT s"]
    rows = []
    for s in scenes:
        vk, mi = s["sides"]["vulkan"]["one_time"], s["sides"]["mitsuba"]["one_time"]
        rows.append([s["name"], _f(vk["shader_compile_s"], ".3f"), _f(vk["scene_upload_s"], ".3f"),
                     _f(vk["blas_build_s"], ".3f"), _f(vk["blas_order_s"], ".3f"),
                     _f(vk["pipeline_creation_s"], ".3f"), _f(mi["export_and_load_s"], ".3f"),
                     _f(mi["jit_first_render_s"], ".3f")])
    return _rows(header, rows)


def scaling_table(blas: list[dict[str, Any]], alias: list[dict[str, Any]]) -> str:
    parts = []
    if blas:
        parts.append(_rows(["triangles", "order", "order s", "build s", "total s"], [
            [str(b["triangles"]), b["order"], _f(b["order_s"], ".4f"), _f(b["build_s"], ".4f"),
             _f(b["total_s"], ".4f")] for b in blas]))
    if alias:
        parts.append(_rows(["env map", "weights s", "alias s", "total s"], [
            [f"{a['width']}x{a['height']}", _f(a["weights_s"], ".4f"), _f(a["build_s"], ".4f"),
             _f(a["total_s"], ".4f")] for a in alias]))
    return "\n\n".join(parts)
