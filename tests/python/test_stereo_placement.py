"""scripts/stereo_placement.py against configs/throw-3d.yaml: the configured cameras are the
script's best pair, they satisfy its rules, and the rules reject a camera that sees the ball in
front of the floor (independent check: a ray traced by hand)."""
import importlib.util
import math
import os
import re

import numpy as np

from conftest import ROOT


def load_script():
    spec = importlib.util.spec_from_file_location("stereo_placement", os.path.join(ROOT, "scripts", "stereo_placement.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def config_vector(key):
    text = open(os.path.join(ROOT, "configs", "throw-3d.yaml")).read()
    m = re.search(r"^\s*" + key + r":\s*\[([^\]]*)\]", text, re.M)
    return np.array([float(v) for v in m.group(1).split(",")])


def test_the_configured_cameras_satisfy_the_criterion():
    sp = load_script()
    pts = sp.flights()
    target = (pts.min(0) + pts.max(0)) / 2
    assert np.allclose(target, config_vector("stereo_target_m"), atol=0.006)
    a, b = config_vector("stereo_a_position_m"), config_vector("stereo_b_position_m")
    for cam in (a, b):
        assert sp.coverage(cam, target, pts) is not None
        assert np.linalg.norm(pts - cam, axis=1).min() >= 0.6
    u, v = a - target, b - target
    angle = math.degrees(math.acos(u.dot(v) / np.linalg.norm(u) / np.linalg.norm(v)))
    assert 70.0 <= angle <= 110.0
    _, pairs = sp.best_pairs(pts, target)  # and they are the search's best pair
    assert np.allclose(pairs[0][2][2], a) and np.allclose(pairs[0][3][2], b)


def test_a_camera_seeing_the_ball_in_front_of_the_floor_is_rejected():
    sp = load_script()
    pts = sp.flights()
    target = (pts.min(0) + pts.max(0)) / 2
    cam = np.array([2.9, 1.4, 1.2])  # the earlier camera A, looking down at the catch
    catch = pts[np.argmin(pts[:, 2] + 10 * np.linalg.norm(pts[:, :2] - [0.5, -0.3], axis=1))]
    d = catch - cam
    t = -cam[2] / d[2]  # by hand: where the ray beyond the ball meets z = 0
    hit = cam[:2] + t * d[:2]
    assert d[2] < 0 and abs(hit[0]) < 3 and abs(hit[1]) < 3  # on the floor
    assert sp.coverage(cam, target, pts) is None
