"""What :func:`foldfin.identification.identify` found: an :class:`IdentificationResult`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from foldfin.config.params import Config
from foldfin.formats.jsonable import jsonable
from foldfin.identification.bench import BenchRow
from foldfin.identification.body import AddedMass, DropFit
from foldfin.identification.evaluate import SimData
from foldfin.identification.fit import FitResult
from foldfin.identification.record_format import Record
from foldfin.identification.spec import FitSpec
from foldfin.identification.swim import Experiment, SwimProblem

__all__ = ["IdentificationResult"]


@dataclass
class IdentificationResult:
    """Everything :func:`identify` found."""

    spec: FitSpec
    initial_config: Config
    config: Config
    bench_rows: list[BenchRow]
    bench_row: BenchRow | None
    drop_fit: DropFit | None
    drop_record: Record | None
    spheroid: AddedMass
    stages: list[FitResult]
    experiments: list[Experiment]
    validation: SwimProblem | None
    validation_sims: list[SimData]
    validation_infos: list[dict[str, Any]]
    applied: dict[str, dict[str, float]]
    n_simulations: int
    wall_s: float
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return jsonable({
            "fit_file": str(self.spec.path), "base": self.spec.base_label,
            "bench": [r.to_dict() for r in self.bench_rows],
            "bench_fin": self.spec.bench_fin,
            "drop_test": None if self.drop_fit is None else {
                "drag_coefficient": self.drop_fit.drag_coefficient,
                "se": self.drop_fit.drag_coefficient_se, "ci95": self.drop_fit.ci95,
                "release_time_s": self.drop_fit.release_time,
                "terminal_speed_m_s": self.drop_fit.terminal_speed,
                "rms_residual_m": self.drop_fit.rms_residual},
            "spheroid_added_mass": {"m_x": self.spheroid.m_x, "m_y": self.spheroid.m_y,
                                    "J_z": self.spheroid.j_z, "k1": self.spheroid.k1,
                                    "k2": self.spheroid.k2, "k_rot": self.spheroid.k_rot},
            "added_mass_used": self.spec.added_mass,
            "applied": self.applied,
            "stages": [s.to_dict() for s in self.stages],
            "n_simulations": self.n_simulations, "wall_s": self.wall_s,
            "warnings": self.warnings,
        })


