"""What is measured: the paper's steady-state figures of a run, and the signal tools behind them.

* :mod:`~foldfin.metrics.signals` -- array-in, number-out tools: cycle averages, steady-state
  detection, circle fits, the Strouhal excursion, nRMSE (Eq. 18), the gap-aware
  Savitzky-Golay derivative;
* :mod:`~foldfin.metrics.performance` -- :func:`analyse` a run into :class:`Metrics`: speed,
  turning radius and speed, powers (A9-A11), cost of transport, efficiencies, Strouhal number
  (Secs. 4.3, 5.1-5.4); a six-degree-of-freedom run into :class:`SpatialMetrics`, with
* :mod:`~foldfin.metrics.depth` -- :class:`DepthMetrics`: depth change per stroke, dive rate,
  heave, pitch and roll amplitudes, mean pitch and roll.

Layer 5: imports :mod:`foldfin.formats` (strict-JSON values) and :mod:`foldfin.model.scenario`
(the stroke tolerance) of foldfin; it reads a Result by its channel names.
"""

from foldfin.metrics.depth import DEPTH_METRIC_UNITS as DEPTH_METRIC_UNITS
from foldfin.metrics.depth import DepthMetrics as DepthMetrics
from foldfin.metrics.depth import cycle_changes as cycle_changes
from foldfin.metrics.depth import cycle_swings as cycle_swings
from foldfin.metrics.depth import depth_metrics as depth_metrics
from foldfin.metrics.performance import METRIC_STATUSES as METRIC_STATUSES
from foldfin.metrics.performance import METRIC_UNITS as METRIC_UNITS
from foldfin.metrics.performance import Metrics as Metrics
from foldfin.metrics.performance import SpatialMetrics as SpatialMetrics
from foldfin.metrics.performance import analyse as analyse
from foldfin.metrics.performance import driven_fin as driven_fin
from foldfin.metrics.signals import STEADY_ABS_FLOOR as STEADY_ABS_FLOOR
from foldfin.metrics.signals import NotSteadyError as NotSteadyError
from foldfin.metrics.signals import cycle_means as cycle_means
from foldfin.metrics.signals import cycle_peak_to_peak as cycle_peak_to_peak
from foldfin.metrics.signals import fit_circle as fit_circle
from foldfin.metrics.signals import nrmse as nrmse
from foldfin.metrics.signals import savgol_derivative as savgol_derivative
from foldfin.metrics.signals import savgol_window as savgol_window
from foldfin.metrics.signals import steady_start as steady_start
from foldfin.metrics.signals import steady_window as steady_window
from foldfin.metrics.signals import strouhal as strouhal
from foldfin.metrics.signals import strouhal_excursion as strouhal_excursion
from foldfin.metrics.signals import time_average as time_average

__all__ = ["DEPTH_METRIC_UNITS", "METRIC_STATUSES", "METRIC_UNITS", "STEADY_ABS_FLOOR",
           "DepthMetrics", "Metrics", "NotSteadyError", "SpatialMetrics", "analyse",
           "cycle_changes", "cycle_means", "cycle_peak_to_peak", "cycle_swings",
           "depth_metrics", "driven_fin", "fit_circle", "nrmse", "savgol_derivative",
           "savgol_window", "steady_start", "steady_window", "strouhal", "strouhal_excursion",
           "time_average"]
