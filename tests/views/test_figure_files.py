"""The one owner of figures to files: reproducible PNG bytes, and an atomic saver."""

import os

import pytest

from foldfin.views.figure_files import png_bytes, pyplot, save_figure


def _figure():
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0.0, 1.0, 2.0], [0.0, 1.0, 4.0], label="x^2")
    ax.legend()
    return fig


def test_the_same_figure_gives_the_same_png_bytes_without_metadata():
    first, second = png_bytes(_figure(), 80), png_bytes(_figure(), 80)
    assert first == second and first.startswith(b"\x89PNG")
    assert b"Software" not in first and b"matplotlib" not in first
    assert png_bytes(_figure(), 40) != first  # the resolution is the caller's


def test_saved_png_and_svg_are_reproducible(tmp_path):
    a = save_figure(_figure(), [tmp_path / "a.png", tmp_path / "a.svg"], 80)
    b = save_figure(_figure(), [tmp_path / "b.png", tmp_path / "b.svg"], 80)
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert b"<dc:date>" not in a[1].read_bytes()


def _exploding():
    """A figure whose save writes a part of the file and then fails."""
    fig = _figure()

    def savefig(target, **kwargs):
        with open(target, "wb") as handle:
            handle.write(b"\x89PNG half")
        raise RuntimeError("disk full")

    fig.savefig = savefig
    return fig


def test_a_save_that_raises_leaves_no_partial_file(tmp_path):
    with pytest.raises(RuntimeError, match="disk full"):
        save_figure(_exploding(), tmp_path / "f.png", 80)
    assert os.listdir(tmp_path) == []


def test_a_save_that_raises_keeps_the_file_it_would_replace(tmp_path):
    old = tmp_path / "f.png"
    old.write_bytes(b"the previous figure")
    with pytest.raises(RuntimeError):
        save_figure(_exploding(), [old, tmp_path / "f.svg"], 80)
    assert os.listdir(tmp_path) == ["f.png"] and old.read_bytes() == b"the previous figure"


def test_an_unknown_format_is_refused_naming_the_path(tmp_path):
    with pytest.raises(ValueError, match=r"^save_figure: path: expected a .png or .svg file"):
        save_figure(_figure(), tmp_path / "f.jpg", 80)
