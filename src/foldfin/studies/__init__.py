"""The paper's studies (Secs. 4.3-5.4) run with the model: ``foldfin reproduce``.

* :mod:`~foldfin.studies.plan` -- :class:`Plan` (:data:`FULL`, :data:`QUICK`): which runs
  (:func:`plan_points`, and the bending panels of the panel-stiffness figure,
  :func:`panel_points`);
* :mod:`~foldfin.studies.run` -- :func:`run_study`: every distinct run once, in parallel,
  gathered into a :class:`Study`; :func:`check_plan`: every run checked before any runs;
* :mod:`~foldfin.studies.tables` -- the table behind each figure and table;
* :mod:`~foldfin.studies.compare` -- the model beside the paper's numbers;
* :mod:`~foldfin.studies.figures` -- one function per figure;
* :mod:`~foldfin.studies.report` -- the Markdown and self-contained HTML report;
* :mod:`~foldfin.studies.reproduction` -- :func:`reproduce`: all of it, written into a folder.

Layer 9: imports :mod:`foldfin.sweep` (the resumable engine of its runs) and below; never
:mod:`foldfin.identification`, :mod:`foldfin.design` or :mod:`foldfin.control` (its siblings).
"""

from foldfin.studies.compare import Comparison as Comparison
from foldfin.studies.compare import compare as compare
from foldfin.studies.compare import format_rel as format_rel
from foldfin.studies.plan import FULL as FULL
from foldfin.studies.plan import QUICK as QUICK
from foldfin.studies.plan import Plan as Plan
from foldfin.studies.plan import StudyPoint as StudyPoint
from foldfin.studies.plan import panel_points as panel_points
from foldfin.studies.plan import plan_points as plan_points
from foldfin.studies.plan import plan_tasks as plan_tasks
from foldfin.studies.plan import point_config as point_config
from foldfin.studies.reproduction import expected_files as expected_files
from foldfin.studies.reproduction import reproduce as reproduce
from foldfin.studies.run import Study as Study
from foldfin.studies.run import check_plan as check_plan
from foldfin.studies.run import planned_configs as planned_configs
from foldfin.studies.run import run_study as run_study
from foldfin.studies.run import runs_table as runs_table
from foldfin.studies.tables import FIG15_ORDER as FIG15_ORDER
from foldfin.studies.tables import FIG18_ORDER as FIG18_ORDER
from foldfin.studies.tables import figure_tables as figure_tables

__all__ = ["FIG15_ORDER", "FIG18_ORDER", "FULL", "QUICK", "Comparison", "Plan", "Study",
           "StudyPoint", "check_plan", "compare", "expected_files", "figure_tables",
           "format_rel", "panel_points", "plan_points", "plan_tasks", "planned_configs",
           "point_config", "reproduce", "run_study", "runs_table"]
