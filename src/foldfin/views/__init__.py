"""Views: pictures of a run; they draw and hold no physics.

* :mod:`~foldfin.views.plots` -- the run figure (surge velocity, hinge and panel angles, path;
  the paper's Figs. 13-15);
* :mod:`~foldfin.views.animate` -- a top-view GIF or MP4 of a run;
* :mod:`~foldfin.views.figure_files` -- the one selection of matplotlib's Agg backend, a
  figure's PNG bytes and a figure saved atomically (reproducible bytes), for every package
  that draws.

Layer 6: imports :mod:`foldfin.formats` and :mod:`foldfin.config` (the fin geometry) only.
"""
