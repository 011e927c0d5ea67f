"""From camera to records: tracking the robot and the fin panels in video.

* :func:`track_video` / :func:`write_camera_record` (``foldfin track``): the robot's pose in
  every frame of an overhead video (ArUco markers, or background subtraction for an unmarked
  robot) through a homography from known points, the LED's onset as time zero, written as the
  camera record ``foldfin identify`` reads;
* :func:`track_panel` / :func:`write_panel_record` (``foldfin track-panel``): the panel's
  angle per frame of a bench video, as the free-decay or load-deflection record
  ``foldfin bench-table`` reads;
* :func:`track_bending` / :func:`write_bending_record` (``foldfin track-panel`` with a
  ``[bending]`` sidecar): a bending panel's deflection at its tip and mid-chord per frame,
  as the same kinds' ``tip`` and ``mid`` channels;
* :func:`render_swim`, :func:`render_panel`, :func:`render_bending`: synthetic camera videos,
  with their truth, to test them against.

OpenCV is the optional extra ``foldfin[video]`` (:mod:`foldfin.video.opencv`).
"""

from foldfin.video.bending import BendingTrack as BendingTrack
from foldfin.video.bending import track_bending as track_bending
from foldfin.video.bending import write_bending_record as write_bending_record
from foldfin.video.homography import Homography as Homography
from foldfin.video.homography import HomographyError as HomographyError
from foldfin.video.homography import fit_homography as fit_homography
from foldfin.video.homography import refine_points as refine_points
from foldfin.video.led import LedOnset as LedOnset
from foldfin.video.led import led_onset as led_onset
from foldfin.video.markers import MarkerLayout as MarkerLayout
from foldfin.video.opencv import VideoUnavailable as VideoUnavailable
from foldfin.video.panel import PanelTrack as PanelTrack
from foldfin.video.panel import track_panel as track_panel
from foldfin.video.panel import write_panel_record as write_panel_record
from foldfin.video.render import BenchCamera as BenchCamera
from foldfin.video.render import SwimTruth as SwimTruth
from foldfin.video.render import TankCamera as TankCamera
from foldfin.video.render import free_decay_motion as free_decay_motion
from foldfin.video.render import load_deflection_motion as load_deflection_motion
from foldfin.video.render import render_panel as render_panel
from foldfin.video.render import render_swim as render_swim
from foldfin.video.render_bending import BendingCamera as BendingCamera
from foldfin.video.render_bending import bending_bench_motion as bending_bench_motion
from foldfin.video.render_bending import render_bending as render_bending
from foldfin.video.source import VideoError as VideoError
from foldfin.video.spec import SpecError as SpecError
from foldfin.video.spec import load_panel_spec as load_panel_spec
from foldfin.video.spec import load_track_spec as load_track_spec
from foldfin.video.track import Track as Track
from foldfin.video.track import TrackError as TrackError
from foldfin.video.track import track_video as track_video
from foldfin.video.track import write_camera_record as write_camera_record

__all__ = ["BenchCamera", "BendingCamera", "BendingTrack", "Homography", "HomographyError",
           "LedOnset", "MarkerLayout", "PanelTrack", "SpecError", "SwimTruth", "TankCamera",
           "Track", "TrackError", "VideoError", "VideoUnavailable", "bending_bench_motion",
           "fit_homography", "free_decay_motion", "led_onset", "load_deflection_motion",
           "load_panel_spec", "load_track_spec", "refine_points", "render_bending",
           "render_panel", "render_swim", "track_bending", "track_panel", "track_video",
           "write_bending_record", "write_camera_record", "write_panel_record"]
