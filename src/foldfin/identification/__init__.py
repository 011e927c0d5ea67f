"""Identification: from raw tank and bench measurements to model coefficients with confidence.

The pipeline of Section 4 of the paper, module by module:

* :mod:`~foldfin.identification.record_format` -- the record format (CSV/Parquet data plus a
  TOML sidecar): kinds, units, the sidecar's schema, :class:`Record`, :func:`write_record`
  (what the synthetic tank and ``foldfin.video`` write);
* :mod:`~foldfin.identification.record_load` -- the loader that validates a record before
  anything is fitted and converts it to SI units;
* :mod:`~foldfin.identification.align` -- resampling and a record's clock offset against a
  reference;
* :mod:`~foldfin.identification.bench` -- joint stiffness from load-deflection tests, joint
  damping from free-decay traces, and the Table I builder (Sec. 4.2);
* :mod:`~foldfin.identification.bending` -- a bending panel's E t^3 / 12 and loss factor from
  its tip load-deflection and free-decay records;
* :mod:`~foldfin.identification.body` -- the drop-test drag fit and the added masses of a
  prolate spheroid from Lamb's k-factors (Sec. 4.4);
* :mod:`~foldfin.identification.evaluate` -- :class:`Evaluator`, the simulations of a fit in
  parallel on the shared process pool;
* :mod:`~foldfin.identification.swim` -- free-swimming experiments, the track estimators and
  :class:`SwimProblem`, the residuals of simulations against them (Secs. 4.4, 5.2-5.3);
* :mod:`~foldfin.identification.fit` -- :class:`FitParameter` and :func:`fit_parameters`, one
  staged fit of simulations to free-swimming records (Secs. 4.4, 5.2);
* :mod:`~foldfin.identification.fit_methods` -- where a fit starts: :class:`Multistart`,
  :class:`DifferentialEvolution`, :class:`Local`;
* :mod:`~foldfin.identification.fit_stats` -- sandwich covariance, :class:`Estimate` and the
  identifiability diagnostics (:class:`IdentifiabilityLimits`), pure linear algebra;
* :mod:`~foldfin.identification.spec` -- ``FIT.toml`` read and validated (:func:`load_fit_spec`);
* :mod:`~foldfin.identification.pipeline` -- :func:`identify`: the whole pipeline from one file;
* :mod:`~foldfin.identification.result` -- :class:`IdentificationResult`, what it found;
* :mod:`~foldfin.identification.report` -- the validation report (Markdown and HTML);
* :mod:`~foldfin.identification.synthetic` -- the synthetic example tank dataset;
* ``foldfin identify`` and ``foldfin bench-table``: :mod:`foldfin.cli.identify`.

Layer 9 (beside the studies, ``design`` and ``control``): imports the layers below; ``video``
and ``cli`` import it. See ``docs/identification.md``.
"""

from foldfin.identification.align import estimate_offset as estimate_offset
from foldfin.identification.align import refine_offset as refine_offset
from foldfin.identification.align import resample as resample
from foldfin.identification.align import resample_record as resample_record
from foldfin.identification.bench import bench_table as bench_table
from foldfin.identification.bench import fit_free_decay as fit_free_decay
from foldfin.identification.bench import fit_stiffness as fit_stiffness
from foldfin.identification.bending import bending_table as bending_table
from foldfin.identification.body import fit_drop_test as fit_drop_test
from foldfin.identification.body import spheroid_added_mass as spheroid_added_mass
from foldfin.identification.body import spheroid_k_factors as spheroid_k_factors
from foldfin.identification.evaluate import Evaluator as Evaluator
from foldfin.identification.fit import FitParameter as FitParameter
from foldfin.identification.fit import FitResult as FitResult
from foldfin.identification.fit import fit_parameters as fit_parameters
from foldfin.identification.fit_methods import DifferentialEvolution as DifferentialEvolution
from foldfin.identification.fit_methods import Local as Local
from foldfin.identification.fit_methods import Multistart as Multistart
from foldfin.identification.fit_stats import IdentifiabilityLimits as IdentifiabilityLimits
from foldfin.identification.fit_stats import IdentifiabilityWarning as IdentifiabilityWarning
from foldfin.identification.pipeline import identify as identify
from foldfin.identification.record_format import KINDS as KINDS
from foldfin.identification.record_format import SIDECAR as SIDECAR
from foldfin.identification.record_format import Record as Record
from foldfin.identification.record_format import RecordError as RecordError
from foldfin.identification.record_format import write_record as write_record
from foldfin.identification.record_load import load_record as load_record
from foldfin.identification.record_load import load_records as load_records
from foldfin.identification.result import IdentificationResult as IdentificationResult
from foldfin.identification.spec import FitSpec as FitSpec
from foldfin.identification.spec import load_fit_spec as load_fit_spec
from foldfin.identification.swim import SwimObjective as SwimObjective
from foldfin.identification.swim import SwimProblem as SwimProblem
from foldfin.identification.swim import group_experiments as group_experiments

__all__ = ["KINDS", "SIDECAR", "DifferentialEvolution", "Evaluator", "FitParameter", "FitResult",
           "FitSpec", "IdentifiabilityLimits", "IdentifiabilityWarning", "IdentificationResult",
           "Local", "Multistart", "Record", "RecordError", "SwimObjective", "SwimProblem",
           "bench_table", "bending_table", "estimate_offset", "fit_drop_test", "fit_free_decay",
           "fit_parameters", "fit_stiffness", "group_experiments", "identify", "load_fit_spec",
           "load_record", "load_records", "refine_offset", "resample", "resample_record",
           "spheroid_added_mass", "spheroid_k_factors", "write_record"]
