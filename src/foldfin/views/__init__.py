"""Views: pictures of a run; they draw and hold no physics.

* :mod:`~foldfin.views.plots` -- the run figure (surge velocity, hinge and panel angles, path;
  the paper's Figs. 13-15);
* :mod:`~foldfin.views.animate` -- a top-view GIF or MP4 of a run.

Layer 6: imports :mod:`foldfin.formats` and :mod:`foldfin.config` (the fin geometry) only.
"""
