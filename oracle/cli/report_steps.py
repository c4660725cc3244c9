"""The steps `vpt report` runs and at what size: the full record, and the quick subset that
`vpt report --quick` (the main job of `make run`) runs in minutes on 2 cores. Every size the
quick report uses is declared here and nowhere else; the report records which one it was made
at (provenance.json ``size``) and each section of the pages says what it ran.

Why these quick sizes (docs/report.md, "The quick subset", has the measured seconds): the
validate verdict is the whole point, so its one scene keeps its manifest budget; the other
steps keep every section but shrink what they loop over (fewer A/A pairs at a lower spp, one
material of the chi-square grid's combined lobe, the cheapest stress case of each group).

The quick scene is env_rough, not default: default's error at low spp is sun caustics (at 1 spp
the 10 largest of its 393k pixel values carry 82 % of the relMSE), so no replicate count the
main job can afford makes its curves readable; env_rough's 10 largest carry 2 %, and it still
has the env's MIS, a rough metal and a rough dielectric. Its validate budget is also the
cheapest but one of the corpus."""

from __future__ import annotations

from dataclasses import dataclass, field

STEPS = ("validate", "converge", "calibrate", "chi2", "checks", "stress", "mutants")
# Points whose chi-square tables the index shows as heat maps (in the quick slice, too).
CHI2_SHOWN = ("diffuse,theta=30", "specular,theta=60,r=0.5", "combined,theta=60,r=0.5,m=0,orange")


@dataclass(frozen=True)
class StepSize:
    """A step's own arguments at one size and what they mean, in one line for the page."""

    args: tuple[str, ...]
    summary: str


@dataclass(frozen=True)
class ReportSize:
    name: str  # "quick" or "full"
    scenes: tuple[str, ...] | None  # corpus manifests by name; None: the validate corpus
    steps: dict[str, StepSize] = field(default_factory=dict)

    def to_json(self) -> dict[str, object]:
        """The steps as a list, in the order the report runs them (JSON objects are sorted)."""
        return {"name": self.name, "scenes": list(self.scenes) if self.scenes else "corpus",
                "steps": [{"step": k, "args": list(self.steps[k].args),
                           "summary": self.steps[k].summary} for k in STEPS]}


# The cheapest case of each group of the stress battery (vpt stress --list; seconds of the
# --quick part measured with empty caches, docs/report.md), together every way a case is
# judged: against Mitsuba (the metal furnace, the normal map, the firefly clamp's detected bias),
# a closed form (the furnace, the black map) and Vulkan-only checks (tiny maps, far offsets,
# wrapping seeds). env_tiny_1x1_1x2 costs a tenth of a second beside env_all_zero.
QUICK_STRESS = ("roughness_min_metal_furnace", "normal_map_extreme_scale", "env_all_zero",
                "env_tiny_1x1_1x2", "offset_1e5", "rng_seeds_2_31_2_32", "firefly_clamp_1e-3")

QUICK = ReportSize("quick", ("env_rough",), {
    "validate": StepSize((), "env_rough at its manifest budget (the same verdict as the full "
                             "record's on that scene)"),
    "converge": StepSize(("--quick",), "the validate view, 1 to 32 spp with 64 down to 16 "
                                       "replicates per level (at least 64 spp per pixel a "
                                       "level), reference 16 x 256 spp"),
    "calibrate": StepSize(("--pairs", "4", "--scale", "0.0625", "--renderer", "vulkan"),
                          "4 A/A pairs of the Vulkan side at 1/16 of the validate budget: "
                          "the histograms, not a false-alarm rate"),
    "chi2": StepSize(("--samples", "100000", "--metallic", "0", "--colour", "orange"),
                     "the diffuse and specular lobes and the combined lobe of the orange "
                     "dielectric (65 of 185 points), 100k samples a point"),
    "checks": StepSize((), "every check at the CI sample counts"),
    "stress": StepSize(("--only", *QUICK_STRESS),
                       f"{len(QUICK_STRESS)} cases, the cheapest of each group: "
                       f"{', '.join(QUICK_STRESS)}"),
    "mutants": StepSize((), "the image-level defect catalogue"),
})

FULL = ReportSize("full", None, {
    "validate": StepSize((), "every corpus scene at its manifest budget"),
    "converge": StepSize((), "a 96x96 view, 1 to 256 spp with 256 down to 16 replicates per "
                             "level, reference 8 x 1024 spp"),
    "calibrate": StepSize(("--pairs", "20"), "20 A/A pairs per scene, both renderers, at the "
                                             "validate budget"),
    "chi2": StepSize((), "the whole 185-point grid at 400k samples a point"),
    "checks": StepSize((), "every check at the CI sample counts"),
    "stress": StepSize((), "every case of the battery"),
    "mutants": StepSize((), "the image-level defect catalogue"),
})


def size(quick: bool) -> ReportSize:
    return QUICK if quick else FULL
