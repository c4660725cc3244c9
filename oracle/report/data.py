"""The files a report is built from, loaded once, with JSON-pointer references so that every
number on a page can say where it came from (``data-src="validate.json#/scenes/0/p_value"``)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

# Names inside the report folder; `vpt report` writes them, the pages read only these.
VALIDATE = "validate.json"
CONVERGE = "converge/converge.json"
CALIBRATE = "calibrate.json"
CHI2 = "chi2.json"
CHI2_TABLES_DIR = "chi2_tables"  # observed / expected tables (.npz) of kept and failing points
CHECKS = "checks.json"
STRESS = "stress.json"
MUTANTS = "mutants.json"
PROVENANCE = "provenance.json"
MAPS_DIR = "maps"
CONVERGE_DIR = "converge"


@dataclass(frozen=True)
class Ref:
    """A value inside one JSON file and where it is: ``file#/json/pointer``."""

    file: str
    value: Any
    pointer: str = ""

    def __getitem__(self, key: str | int) -> Ref:
        token = str(key).replace("~", "~0").replace("/", "~1")
        return Ref(self.file, self.value[key], f"{self.pointer}/{token}")

    def get(self, key: str, default: Any = None) -> Ref | None:
        if isinstance(self.value, dict) and key in self.value:
            return self[key]
        return None if default is None else Ref(self.file, default, "")

    @property
    def src(self) -> str:
        return f"{self.file}#{self.pointer}"

    def items(self) -> list[tuple[str, Ref]]:
        return [(k, self[k]) for k in self.value]

    def __iter__(self):
        return (self[i] for i in range(len(self.value)))

    def __len__(self) -> int:
        return len(self.value)

    def __bool__(self) -> bool:  # a Ref is there even when its value is empty or None
        return True


def resolve(root: Path, src: str) -> Any:
    """The value a ``data-src`` names (tests use it to check the page against the files)."""
    file, _, pointer = src.partition("#")
    value = json.loads((root / file).read_text())
    for token in pointer.split("/")[1:]:
        token = token.replace("~1", "/").replace("~0", "~")
        value = value[int(token)] if isinstance(value, list) else value[token]
    return value


@dataclass
class ReportData:
    root: Path
    validate: Ref | None = None
    converge: Ref | None = None
    calibrate: Ref | None = None
    chi2: Ref | None = None
    checks: Ref | None = None
    stress: Ref | None = None
    mutants: Ref | None = None
    provenance: Ref | None = None
    missing: list[str] = field(default_factory=list)

    def scene_names(self) -> list[str]:
        names: list[str] = []
        for source in (self.validate, self.converge):
            if source is not None:
                names += [s.value["name"] for s in source["scenes"]
                          if s.value["name"] not in names]
        return names

    def scene(self, source: Ref | None, name: str) -> Ref | None:
        if source is None:
            return None
        return next((s for s in source["scenes"] if s.value["name"] == name), None)

    def exr(self, relative: str) -> np.ndarray | None:
        from oracle.imageio import read_exr

        path = self.root / relative
        return read_exr(path)[0][..., :3] if path.is_file() else None

    def chi2_tables(self, dump: str) -> dict[str, np.ndarray] | None:
        """The observed / expected tables `vpt chi2` kept for a point (its record's ``dump``
        names the text file; the arrays are in the .npz beside it, in CHI2_TABLES_DIR)."""
        path = self.root / CHI2_TABLES_DIR / Path(dump).with_suffix(".npz").name
        if not path.is_file():
            return None
        with np.load(path) as z:
            return {k: z[k] for k in z.files}


def load(root: Path) -> ReportData:
    data = ReportData(Path(root))
    for attr, name in (("validate", VALIDATE), ("converge", CONVERGE), ("calibrate", CALIBRATE),
                       ("chi2", CHI2), ("checks", CHECKS), ("stress", STRESS), ("mutants", MUTANTS),
                       ("provenance", PROVENANCE)):
        path = data.root / name
        if path.is_file():
            setattr(data, attr, Ref(name, json.loads(path.read_text())))
        else:
            data.missing.append(name)
    return data
