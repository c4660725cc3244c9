"""The house's rules, read off the import graph of the source (every import, including those
inside functions): data flows one way — scene input → the two renderers → the statistics core →
verdicts and the CLI — and each concept is defined once. Below all of them sits the leaf utility
package ``vpt_common``, which every layer may import and which imports no other package."""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

import pytest

from tests.helpers.paths import REPO
from vpt_common.packages import PROJECT_PACKAGES

ROOT = REPO
PACKAGES = PROJECT_PACKAGES
LEAF = "vpt_common"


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
            "engines.replicates", "oracle.cli.main"} <= set(MODULES)
    assert "scenes.model" in GRAPH["reference.exporter"]  # the reader does see imports


def test_no_import_cycle():
    assert _cycles() == []


def test_cycle_detection_can_fail(monkeypatch):
    """The companion: a graph with a planted cycle is reported."""
    monkeypatch.setitem(GRAPH, "scenes.model", GRAPH["scenes.model"] | {"scenes.settings"})
    assert any("scenes.model" in c for c in _cycles())


def _outside(target: str, *allowed: str) -> bool:
    return not any(target == a or target.startswith(a + ".") for a in (*allowed, LEAF))


def test_the_utility_package_is_a_leaf():
    """vpt_common imports no other project package, so every layer may import it."""
    bad = [(m, t) for m, t in _edges_from(LEAF) if _outside(t)]
    assert bad == []


def test_the_leaf_rule_can_fail(monkeypatch):
    """The companion: a planted edge from vpt_common into the scene package is reported."""
    monkeypatch.setitem(GRAPH, "vpt_common.errors",
                        GRAPH["vpt_common.errors"] | {"scenes.settings"})
    assert [(m, t) for m, t in _edges_from(LEAF) if _outside(t)] == [
        ("vpt_common.errors", "scenes.settings")]


def test_scene_input_imports_neither_renderer_nor_the_oracle():
    bad = [(m, t) for m, t in _edges_from("scenes") if _outside(t, "scenes")]
    assert bad == []


def test_the_mitsuba_side_imports_no_module_of_the_vulkan_package():
    assert [(m, t) for m, t in _edges_from("reference") if t.startswith("vulkan_pt")] == []


@pytest.mark.parametrize("renderer", ["vulkan_pt", "reference", "engines"])
def test_no_renderer_imports_the_oracle(renderer):
    """Engines (the built-in pass, Mitsuba, the file engine and the seam itself) implement the
    contract of engines/; only the oracle consumes it, so none of them imports the oracle."""
    assert [(m, t) for m, t in _edges_from(renderer) if t.startswith("oracle")] == []


def test_the_renderer_rule_can_fail(monkeypatch):
    """The companion: a planted edge from the pass into the statistics core is reported."""
    monkeypatch.setitem(GRAPH, "vulkan_pt.engine",
                        GRAPH["vulkan_pt.engine"] | {"oracle.stats.welch"})
    assert [(m, t) for m, t in _edges_from("vulkan_pt") if t.startswith("oracle")] == [
        ("vulkan_pt.engine", "oracle.stats.welch")]


def test_the_seam_imports_only_the_scene_model_and_the_utilities():
    """engines/ sits above scenes/ and below both renderers: it names no renderer."""
    bad = [(m, t) for m, t in _edges_from("engines") if _outside(t, "engines", "scenes")]
    assert bad == []


def test_the_statistics_core_is_a_leaf():
    bad = [(m, t) for m, t in _edges_from("oracle.stats") if _outside(t, "oracle.stats")]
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
     "InputError", "RenderSettings", "atomic_file", "atomic_output", "temporary_name",
     "read_channels", "direction_to_uv", "direction_from_angles", "CheckResult", "InvalidSamples",
     "benjamini_hochberg", "Mutation", "write_exr", "make_engine", "EngineConfig",
     "ReplicateRange", "request_seeds", "files_digest",
     "resolve_settings", "StressCheck", "export_dict", "export_xml"],
)
def test_each_concept_is_defined_once(name):
    assert len(_definitions()[name]) == 1, _definitions()[name]


# -- the test tree mirrors the package tree ---------------------------------------------------
TESTS = REPO / "tests"
# Folders of tests/ that are not a package's mirror: shared helpers, and the set-up scripts.
NOT_MIRRORS = {"helpers", "scripts"}


def _test_folders() -> list[Path]:
    return sorted(p for p in TESTS.rglob("*") if p.is_dir() and "__pycache__" not in p.parts)


def test_every_test_folder_mirrors_a_package_folder():
    stray = [
        str(d.relative_to(TESTS)) for d in _test_folders()
        if d.relative_to(TESTS).parts[0] not in NOT_MIRRORS
        and not (REPO / d.relative_to(TESTS)).is_dir()
    ]
    assert stray == []


def test_the_top_of_tests_holds_only_repository_wide_checks():
    top = {p.name for p in TESTS.glob("*.py")}
    assert top == {"__init__.py", "conftest.py", "test_architecture.py"}


def _test_imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
    return {n for n in found if n == "tests" or n.startswith("tests.")}


def test_tests_share_code_only_through_the_helpers_package():
    bad = [
        (str(p.relative_to(REPO)), name)
        for p in sorted(TESTS.rglob("*.py"))
        for name in _test_imports(p)
        if not name.startswith("tests.helpers")
    ]
    assert bad == []


def test_the_mirror_check_can_fail(tmp_path, monkeypatch):
    """The companion: a test folder with no package folder behind it is reported."""
    fake = tmp_path / "tests" / "no_such_package"
    fake.mkdir(parents=True)
    monkeypatch.setattr(sys.modules[__name__], "TESTS", tmp_path / "tests")
    with pytest.raises(AssertionError):
        test_every_test_folder_mirrors_a_package_folder()
