"""The video tests need the ``[video]`` extra (OpenCV); without it the folder is skipped. Their
synthetic videos are the session fixtures of ``tests/support/video_fixtures.py``."""

import pytest

pytest.importorskip("cv2", reason="the video tests need the [video] extra (OpenCV)")
