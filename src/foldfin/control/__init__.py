"""Closed-loop control: the plant, controllers, courses, the run loop, scoring.

* :mod:`~foldfin.control.plant` -- :class:`Plant`, the compiled engine advanced control period
  by control period under a settable :class:`~foldfin.model.command.Actuation`, and the
  :class:`Observation` a controller sees;
* :mod:`~foldfin.control.controllers` -- the protocol the loop calls (:class:`Controller`),
  :class:`OpenLoop`, :class:`HeadingPID`, :class:`ALOS` and their registry :data:`CONTROLLERS`;
* :mod:`~foldfin.control.course` -- a COURSE.toml (:func:`load_course`, :data:`COURSE_FILE`);
* :mod:`~foldfin.control.run` -- the loop (:func:`closed_loop`), :func:`run_course` and
  :func:`~foldfin.control.run.score_course`;
* :mod:`~foldfin.control.scoring` -- step response, cross-track error, energy, and
  :class:`CourseMetrics`, a course run's metrics with their units;
* :mod:`~foldfin.control.depth` -- the six-DOF robot's depth and pitch loop
  (:class:`DepthController`, :class:`DepthSpec`) on the slider or the directional angle;
* :mod:`~foldfin.control.figures` -- the path, heading and depth figures.

Layer 9 (beside the studies): imports the layers below; ``cli`` and ``envs`` import it.
"""

from foldfin.control.controllers import ALOS as ALOS
from foldfin.control.controllers import CONTROLLERS as CONTROLLERS
from foldfin.control.controllers import Controller as Controller
from foldfin.control.controllers import HeadingPID as HeadingPID
from foldfin.control.controllers import OpenLoop as OpenLoop
from foldfin.control.controllers import differential_amplitudes as differential_amplitudes
from foldfin.control.controllers import make_controller as make_controller
from foldfin.control.course import COURSE_FILE as COURSE_FILE
from foldfin.control.course import Course as Course
from foldfin.control.course import load_course as load_course
from foldfin.control.depth import DepthController as DepthController
from foldfin.control.depth import DepthSpec as DepthSpec
from foldfin.control.plant import Observation as Observation
from foldfin.control.plant import Plant as Plant
from foldfin.control.run import CourseRun as CourseRun
from foldfin.control.run import closed_loop as closed_loop
from foldfin.control.run import run_course as run_course
from foldfin.control.scoring import CourseMetrics as CourseMetrics

__all__ = ["ALOS", "CONTROLLERS", "COURSE_FILE", "Controller", "Course", "CourseMetrics",
           "CourseRun", "DepthController", "DepthSpec", "HeadingPID", "Observation", "OpenLoop",
           "Plant", "closed_loop", "differential_amplitudes", "load_course", "make_controller",
           "run_course"]
