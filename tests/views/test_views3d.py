"""The pictures of a six-degree-of-freedom run: the run figure's side view and attitude, and
the animation's side view beside the top view.

Frames are rendered at 1000 px/m (1 px = 1 mm) without supersampling, as in
``test_animate.py``, so that the paper's robot (a = 160 mm, b = 26 mm) lands on known pixels.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from foldfin.config.params import Config
from foldfin.result import Result
from foldfin.views import animate as anim
from foldfin.views.figure_files import png_bytes
from foldfin.views.plots import plot_run

W, H, SCALE = 640, 480, 1000.0
UNITS = {"Z": "m", "q_w": "1", "q_x": "1", "q_y": "1", "q_z": "1", "beta_L": "rad",
         "beta_R": "rad", "pitch": "rad", "roll": "rad"}
PLANAR = {"X": 0.0, "Y": 0.0, "psi": 0.0, "v_x": 0.1, "v_y": 0.0, "omega_z": 0.0,
          "theta_L": -math.pi / 2, "gamma_L1": 0.0, "gamma_L2": 0.0,
          "theta_R": math.pi / 2, "gamma_R1": 0.0, "gamma_R2": 0.0,
          "thrust_L": 0.0, "thrust_R": 0.0}


def pose_3d(pitch: float = 0.0, z: float = -0.15, n: int = 3, spatial: bool = True) -> Result:
    """``n`` samples of one pose: level heading, pitched by ``pitch`` (rad, nose down) at
    height ``z`` (m); ``spatial=False`` leaves out the 3-D channels."""
    values = dict(PLANAR)
    if spatial:
        values.update({"Z": z, "q_w": math.cos(pitch / 2), "q_x": 0.0,
                       "q_y": math.sin(pitch / 2), "q_z": 0.0, "beta_L": 0.0, "beta_R": 0.0,
                       "pitch": pitch, "roll": 0.0})
    t = np.arange(n) * 0.05
    channels = {name: np.full(n, value) for name, value in values.items()}
    units = {name: UNITS[name] for name in channels if name in UNITS}
    return Result(t, channels, config=Config(), units=units)


def frame(result: Result, **kwargs) -> np.ndarray:
    options = {"width": W, "height": H, "scale": SCALE, "center": (0.0, 0.0),
               "supersample": 1, "minimap": False, "text": False}
    options.update(kwargs)
    return anim.render_frame(result, 0, **options)


def side_colour(image: np.ndarray, x: float, z: float, cz: float) -> tuple[int, ...]:
    """The colour of the side view (the right half) at (x, z) m, the view centred on
    (0, ``cz``)."""
    row = int(round(H / 2 - (z - cz) * SCALE))
    col = W // 2 + int(round((W - W // 2) / 2 + x * SCALE))
    return tuple(int(c) for c in image[row, col])


def near(colour: tuple[int, ...], name: str, tol: int = 12) -> bool:
    return max(abs(a - b) for a, b in zip(colour, anim.COLOURS[name])) <= tol


# --------------------------------------------------------------------------- animation

def test_a_3d_frame_is_the_top_view_beside_the_side_view():
    image = frame(pose_3d())
    assert image.shape == (H, W, 3) and image.dtype == np.uint8
    assert np.array_equal(image, frame(pose_3d()))  # pure
    # the left half is the planar top view of the same pose, drawn in half the width
    top = anim.render_frame(pose_3d(spatial=False), 0, width=W // 2, height=H, scale=SCALE,
                            center=(0.0, 0.0), supersample=1, minimap=False, text=False)
    assert np.array_equal(image[:, :W // 2], top)
    assert not np.array_equal(image[:, W // 2:], top)


def test_the_side_view_draws_the_body_pitched_and_the_surface():
    level, pitched = frame(pose_3d(0.0)), frame(pose_3d(math.radians(30.0)))
    # the 1 m tank does not fit in 0.48 m of height: the view follows the body (cz = Z);
    # the points probed lie off the 0.1 m grid
    cz = -0.15
    assert near(side_colour(level, 0.152, cz, cz), "body")  # near the nose (a = 0.16 m)
    assert near(side_colour(pitched, 0.152, cz, cz), "background")
    nose = 0.95 * 0.16 * np.array([math.cos(math.radians(30)), -math.sin(math.radians(30))])
    assert near(side_colour(pitched, nose[0], cz + nose[1], cz), "body")  # nose down
    assert near(side_colour(level, 0.05, 0.0, cz), "surface")  # Z = 0, 0.15 m above
    assert near(side_colour(level, 0.05, 0.02, cz), "air")
    assert near(side_colour(level, 0.05, -0.05, cz), "background")  # water


def test_the_whole_tank_is_in_view_when_it_fits():
    result = pose_3d(z=-0.3)
    image = anim.render_frame(result, 0, width=W, height=H, scale=300.0, center=(0.0, 0.0),
                              supersample=1, minimap=False, text=False)

    def colour(z: float) -> tuple[int, ...]:  # centred on mid-depth, -0.5 m
        row = int(round(H / 2 - (z + 0.5) * 300.0))
        return tuple(int(c) for c in image[row, W // 2 + (W - W // 2) // 4])

    assert near(colour(0.0), "surface") and near(colour(0.05), "air")
    assert near(colour(-1.05), "floor")  # below the 1 m floor
    assert near(colour(-0.65), "background")  # water, off the 0.1 m grid


def test_a_3d_frame_refuses_a_width_without_room_for_both_views():
    with pytest.raises(ValueError, match="side view"):
        anim.render_frame(pose_3d(), 0, width=100, height=80)


def test_a_3d_animation_writes_frames_of_the_asked_size(tmp_path):
    path = tmp_path / "dive.gif"
    count = anim.animate(pose_3d(n=5), path, fps=20.0, width=160, height=96)
    with Image.open(path) as gif:
        assert gif.size == (160, 96) and count == gif.n_frames == 5


def test_side_polygons_lean_the_shafts_by_the_directional_angle():
    geom = anim.FinGeometry.from_config(Config())
    pose = {"X": 0.0, "Z": 0.0, "q_w": 1.0, "q_x": 0.0, "q_y": 0.0, "q_z": 0.0,
            "beta_L": 0.3, "beta_R": -0.2}
    shapes = anim.side_polygons(geom, pose)
    for side, beta in (("L", 0.3), ("R", -0.2)):
        (x0, z0), (x1, z1) = shapes[f"{side}_shaft"]
        assert math.atan2(x1 - x0, z1 - z0) == pytest.approx(beta, abs=1e-12)  # top forward
        assert math.hypot(x1 - x0, z1 - z0) == pytest.approx(geom.root_chord, rel=1e-12)


# --------------------------------------------------------------------------- the figure

def spatial_run(n: int = 400) -> Result:
    """A synthetic straight dive: X at 0.2 m/s, depth from 0.3 m at 1 cm/s, pitch swinging."""
    t = np.arange(n) * 0.05
    channels = {name: np.full(n, value) for name, value in PLANAR.items()}
    channels.update(X=0.2 * t, Z=-0.3 - 0.01 * t, pitch=0.05 + 0.02 * np.sin(4.7 * t),
                    roll=0.01 * np.sin(4.7 * t))
    return Result(t, channels, config=Config(),
                  units={name: UNITS[name] for name in ("Z", "pitch", "roll")})


def test_a_3d_run_figure_has_the_side_view_and_the_attitude():
    fig = plot_run(spatial_run(), mean_speed=0.2)
    assert len(fig.axes) == 6
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[4].startswith("(e) Side view") and titles[5].startswith("(f) Pitch")
    side = fig.axes[4]
    assert side.yaxis_inverted()  # depth grows downwards
    path = side.get_lines()[0]
    np.testing.assert_array_equal(path.get_ydata(), 0.3 + 0.01 * spatial_run().time)
    levels = [line.get_ydata()[0] for line in side.get_lines() if line.get_label()
              in ("surface", "floor")]
    assert levels == [0.0, Config().body3d.tank_depth]
    attitude = fig.axes[5].get_lines()
    np.testing.assert_allclose(attitude[0].get_ydata(), np.degrees(spatial_run()["pitch"]))
    png_bytes(fig, 40)


def test_a_3d_run_figure_has_reproducible_bytes_and_a_planar_one_stays_2x2():
    first = png_bytes(plot_run(spatial_run(), mean_speed=0.2), 60)
    assert png_bytes(plot_run(spatial_run(), mean_speed=0.2), 60) == first
    planar = plot_run(pose_3d(n=40, spatial=False))
    assert len(planar.axes) == 4
    assert png_bytes(planar, 60) != first
