"""The pose filter: jitter, outliers, confirmed jumps, occlusion age, heading unwrapping."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from arena.vision.pose_filter import FilterSettings, PoseFilter

DT = 1 / 30


def test_still_noisy_marker_stays_put() -> None:
    rng = np.random.default_rng(0)
    pose_filter = PoseFilter()
    raw, smooth = [], []
    for i in range(300):
        x, y = 1.0 + rng.normal(0, 0.001), 0.5 + rng.normal(0, 0.001)
        fix = pose_filter.update(7, x, y, 0.3 + rng.normal(0, 0.005), i * DT)
        assert fix is not None
        if i > 30:
            raw.append(math.hypot(x - 1.0, y - 0.5))
            smooth.append(math.hypot(fix.x - 1.0, fix.y - 0.5))
    assert max(smooth) < 0.8 * max(raw)
    assert np.sqrt(np.mean(np.square(smooth))) < 0.7 * np.sqrt(np.mean(np.square(raw)))


def test_single_outlier_is_rejected() -> None:
    pose_filter = PoseFilter()
    for i in range(30):
        pose_filter.update(1, 1.0, 1.0, 0.0, i * DT)
    assert pose_filter.update(1, 2.0, 1.0, 0.0, 30 * DT) is None
    fix = pose_filter.update(1, 1.0, 1.0, 0.0, 31 * DT)
    assert fix is not None
    assert fix.x == pytest.approx(1.0, abs=1e-6)


def test_heading_outlier_is_rejected() -> None:
    pose_filter = PoseFilter()
    for i in range(30):
        pose_filter.update(1, 1.0, 1.0, 0.0, i * DT)
    assert pose_filter.update(1, 1.0, 1.0, math.pi, 30 * DT) is None


def test_jump_confirmed_by_following_frames_moves_the_track() -> None:
    pose_filter = PoseFilter(FilterSettings(confirm=3))
    for i in range(30):
        pose_filter.update(1, 1.0, 1.0, 0.0, i * DT)
    assert pose_filter.update(1, 2.0, 1.5, 0.0, 30 * DT) is None
    assert pose_filter.update(1, 2.0, 1.5, 0.0, 31 * DT) is None
    fix = pose_filter.update(1, 2.0, 1.5, 0.0, 32 * DT)
    assert fix is not None
    assert (fix.x, fix.y) == pytest.approx((2.0, 1.5))


def test_moving_marker_is_followed() -> None:
    pose_filter = PoseFilter()
    for i in range(90):
        pose_filter.update(2, 0.5 + 0.1 * i * DT, 1.0, 0.0, i * DT)
    fix = pose_filter.fix(2)
    assert fix is not None
    assert fix.x == pytest.approx(0.5 + 0.1 * 89 * DT, abs=0.002)


def test_occlusion_age_grows_and_old_tracks_restart() -> None:
    pose_filter = PoseFilter(FilterSettings(lost_after=2.0))
    pose_filter.update(3, 1.0, 1.0, 0.0, 10.0)
    assert pose_filter.age(3, 10.0) == 0.0
    assert pose_filter.age(3, 10.5) == pytest.approx(0.5)
    assert pose_filter.age(3, 12.0) == pytest.approx(2.0)
    assert pose_filter.age(4, 12.0) is None
    # After a long occlusion a far-away sighting is a fresh start, not an outlier.
    fix = pose_filter.update(3, 2.5, 0.3, 1.0, 13.0)
    assert fix is not None
    assert (fix.x, fix.y, fix.heading) == pytest.approx((2.5, 0.3, 1.0))
    assert pose_filter.age(3, 13.0) == 0.0


def test_heading_turning_through_pi_never_flips() -> None:
    pose_filter = PoseFilter()
    headings = []
    for i in range(120):
        truth = 2.8 + 1.5 * i * DT  # crosses +pi after a few frames
        fix = pose_filter.update(5, 1.0, 1.0, math.remainder(truth, 2 * math.pi), i * DT)
        assert fix is not None
        assert -math.pi < fix.heading <= math.pi
        headings.append(fix.heading)
    steps = [abs(math.remainder(b - a, 2 * math.pi)) for a, b in itertools.pairwise(headings)]
    assert max(steps) < 0.1
    assert math.remainder(headings[-1] - (2.8 + 1.5 * 119 * DT), 2 * math.pi) == pytest.approx(
        0.0, abs=0.02
    )


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="max_speed"):
        FilterSettings(max_speed=0.0)
