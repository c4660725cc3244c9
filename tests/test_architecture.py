"""The house's rules, read off the import graph of the source (every import, including those
inside functions): data flows one way — scene input → the two renderers → the statistics core →
verdicts and the CLI — and each concept is defined once."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("scenes", "vulkan_pt", "reference", "oracle")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {
        _module_name(p): p
        for pkg in PACKAGES
        for p in (ROOT / pkg).rglob("*.py")
        if "__pycache__" not in p.parts
    }


MODULES = _modules()


def _resolve(name: str) -> str | None:
    """The project module an imported name lives in (longest existing prefix)."""
    parts = name.split(".")
    while parts:
        candidate = ".".join(parts)
        if candidate in MODULES:
            return candidate
        parts.pop()
    return None


def _imports(module: str) -> set[str]:
    tree = ast.parse(MODULES[module].read_text())
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            # `from pkg import sub` imports the submodule when there is one
            names = [f"{node.module}.{a.name}" for a in node.names] + [node.module]
        else:
            continue
        for n in names:
            target = _resolve(n)
            if target is not None and target != module:
                found.add(target)
    return found


GRAPH = {m: _imports(m) for m in MODULES}


def _cycles() -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return out


def _edges_from(prefix: str) -> list[tuple[str, str]]:
    return [
        (m, t)
        for m, targets in GRAPH.items()
        if m == prefix or m.startswith(prefix + ".")
        for t in sorted(targets)
    ]


def test_the_graph_sees_the_packages():
    assert {"scenes.gltf_loader", "vulkan_pt.renderer", "reference.exporter",
            "oracle.stats.replicates", "oracle.cli.main"} <= set(MODULES)
    assert "scenes.model" in GRAPH["reference.exporter"]  # the reader does see imports


def test_no_import_cycle():
    assert _cycles() == []


def test_cycle_detection_can_fail(monkeypatch):
    """The companion: a graph with a planted cycle is reported."""
    monkeypatch.setitem(GRAPH, "scenes.model", GRAPH["scenes.model"] | {"scenes.settings"})
    assert any("scenes.model" in c for c in _cycles())


def test_scene_input_imports_neither_renderer_nor_the_oracle():
    bad = [(m, t) for m, t in _edges_from("scenes") if not t.startswith("scenes")]
    assert bad == []


def test_the_mitsuba_side_imports_no_module_of_the_vulkan_package():
    assert [(m, t) for m, t in _edges_from("reference") if t.startswith("vulkan_pt")] == []


@pytest.mark.parametrize("renderer", ["vulkan_pt", "reference"])
def test_renderers_use_only_the_statistics_core_of_the_oracle(renderer):
    bad = [
        (m, t)
        for m, t in _edges_from(renderer)
        if t.startswith("oracle") and not t.startswith("oracle.stats")
    ]
    assert bad == []


def test_the_statistics_core_is_a_leaf():
    bad = [(m, t) for m, t in _edges_from("oracle.stats") if not t.startswith("oracle.stats")]
    assert bad == []


def test_only_the_cli_imports_the_cli():
    bad = [
        (m, t)
        for m, targets in GRAPH.items()
        if not m.startswith("oracle.cli")
        for t in targets
        if t.startswith("oracle.cli")
    ]
    assert bad == []


def _definitions() -> dict[str, list[str]]:
    defs: dict[str, list[str]] = defaultdict(list)
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.ClassDef):
                defs[node.name].append(module)
    return defs


@pytest.mark.parametrize(
    "name",
    ["sidak", "sidak_z", "holm", "replicate_seed", "replicate_moments", "ReplicateResult",
     "InputError", "RenderSettings"],
)
def test_each_concept_is_defined_once(name):
    assert len(_definitions()[name]) == 1, _definitions()[name]
