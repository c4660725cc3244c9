"""The order of `vpt validate --shader-dir DIR --fail-fast`: the corpus scenes and the shader
battery's stopping forms as one sequence, most catalogue defects caught per second first.

Both tables are greedy orders over disjoint halves of the catalogue (image-level entries are
caught by scenes, shader-level ones by checks: oracle/verdicts/order/scene_order.json and
oracle/verdicts/order/check_order.json), and a greedy order's rates never increase, so merging the
two by rate is the greedy order of the whole catalogue: a cheap check that catches several
shader defects runs before a slow scene that catches one image defect, and the other way round.
Scenes the table does not name and checks that catch no entry come last (the checks then run in
the full battery after every scene, as they would without --fail-fast).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from oracle.verdicts.order.scene_order import fail_fast_order


@dataclass(frozen=True)
class Step:
    kind: str  # "scene" (validate_scene on path) or "check" (BatteryRun.decisive on name)
    name: str
    path: Path | None
    defects_per_second: float  # its table's rate when it was taken (0: it catches none)


def pipeline(paths: list[Path], checks: list[str], scene_rows: list[dict[str, Any]],
             check_rows: list[dict[str, Any]]) -> list[Step]:
    """Every scene of ``paths`` and the decisive forms of those of ``checks`` that the check
    table names with a defect, merged by rate (scenes first on a tie)."""
    scene_rate = {r["scene"]: float(r["defects_per_second"]) for r in scene_rows}
    scenes = [Step("scene", p.stem, p, scene_rate.get(p.stem, 0.0))
              for p in fail_fast_order(paths, [r["scene"] for r in scene_rows])]
    wanted = set(checks)
    tried = [Step("check", r["check"], None, float(r["defects_per_second"]))
             for r in check_rows if r["check"] in wanted and r["new_defects"]]
    out: list[Step] = []
    i = j = 0
    while i < len(scenes) or j < len(tried):
        take_scene = j >= len(tried) or (
            i < len(scenes) and scenes[i].defects_per_second >= tried[j].defects_per_second)
        if take_scene:
            out.append(scenes[i])
            i += 1
        else:
            out.append(tried[j])
            j += 1
    return out
