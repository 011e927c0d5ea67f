"""Views: pictures of a run; they draw and hold no physics.

* :mod:`~foldfin.views.plots` -- the run figure (surge velocity, hinge and panel angles, path;
  the paper's Figs. 13-15; a six-degree-of-freedom run's side view and pitch and roll);
* :mod:`~foldfin.views.animate` -- a top-view GIF or MP4 of a run, with the side view beside
  it for a six-degree-of-freedom run;
* :mod:`~foldfin.views.figure_files` -- the one selection of matplotlib's Agg backend, a
  figure's PNG bytes and a figure saved atomically (reproducible bytes), for every package
  that draws.

Layer 6: imports :mod:`foldfin.formats`, :mod:`foldfin.config` (the fin geometry) and, for
the channels a six-degree-of-freedom run carries, :mod:`foldfin.metrics.depth`.
"""
