#!/usr/bin/env python3
"""Stereo event-camera placement for configs/throw-3d.yaml (the thrower 1.5-2.5 m from the robot).

Criterion (README "3-D catching", the cameras for the thrower):
  1. Flights: 300 throws drawn from the config's `ball.throw` ranges (experiment/thrower.hpp:
     aim (0.5, -0.3), bearing -31 deg, 1.5-2.5 m from the base, release 0.27-0.33 m, apex
     0.55-0.65 m above it, +-0.3 m lateral, +-0.05 m along), 15 points each from the release to
     the catching plane (z = 0.381 m). The stereo target is the centre of their bounding box.
  2. A candidate camera looks at the target (up = +z, 600 px focal length, 640 x 480: the
     perception.stereo_* defaults) and must
       - hold every flight point within 0.85 of its half image (a margin for the ball's radius);
       - never see the ball against the floor: the ray beyond any flight point must not hit the
         3 m x 3 m grey floor (the orange ball on it is below the event threshold);
       - stay 0.6 m from every flight point and 1.2 m from the base's z axis.
  3. Pairs whose rays meet at the target at 70-110 deg; the pair with the smallest larger mean
     distance to the flight points (the triangulation error grows with the distance) wins.
Prints the target and the best pairs. Candidates: a 0.25 m grid in x, y; heights 0.1-1.4 m.
"""
import math
import random

import numpy as np

G, PLANE = 9.81, 0.35 + 0.031
FOCAL, HALF_W, HALF_H, MARGIN = 600.0, 320.0, 240.0, 0.85


def flights(n=300, seed=1):
    b = math.radians(-31.0)
    out = np.array([math.cos(b), math.sin(b)])
    across = np.array([-out[1], out[0]])
    aim = np.array([0.5, -0.3])
    rng = random.Random(seed)
    pts = []
    for _ in range(n):
        dist, rz = rng.uniform(1.5, 2.5), rng.uniform(0.27, 0.33)
        apex, lat, along = rng.uniform(0.55, 0.65), rng.uniform(-0.3, 0.3), rng.uniform(-0.05, 0.05)
        p = aim.dot(out)
        s = -p + math.sqrt(p * p - aim.dot(aim) + dist * dist)  # thrower.cpp offset_along_bearing
        rel, tgt = aim + s * out, aim + lat * across - along * out
        vz0 = math.sqrt(2 * G * apex)
        tau = (vz0 + math.sqrt(vz0 * vz0 + 2 * G * (rz - PLANE))) / G
        vh = (tgt - rel) / tau
        for t in np.linspace(0.0, tau, 15):
            pts.append([rel[0] + vh[0] * t, rel[1] + vh[1] * t, rz + vz0 * t - 0.5 * G * t * t])
    return np.array(pts)


def coverage(cam, target, pts):
    """Largest image fraction used, and the mean distance; None if a rule fails."""
    z = target - cam
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    d = pts - cam
    depth = d @ z
    if (depth <= 0.3).any():
        return None
    down = d[:, 2] < 0
    t = np.where(down, -cam[2] / np.where(down, d[:, 2], -1.0), 0.0)
    hit = cam[None, :2] + t[:, None] * d[:, :2]
    if (down & (np.abs(hit[:, 0]) < 3) & (np.abs(hit[:, 1]) < 3)).any():
        return None
    used = max(np.abs(FOCAL * (d @ x) / depth).max() / HALF_W, np.abs(FOCAL * (d @ y) / depth).max() / HALF_H)
    return (used, np.linalg.norm(d, axis=1).mean()) if used <= MARGIN else None


def best_pairs(pts, target):
    """Camera pairs passing the rules, best first: (larger mean distance, ray angle, A, B)."""
    ok = []
    for cx in np.arange(-3.0, 6.01, 0.25):
        for cy in np.arange(-6.0, 4.01, 0.25):
            if math.hypot(cx, cy) < 1.2:
                continue
            for cz in (0.1, 0.2, 0.3, 0.5, 0.8, 1.1, 1.4):
                cam = np.array([cx, cy, cz])
                if np.linalg.norm(pts - cam, axis=1).min() < 0.6:
                    continue
                c = coverage(cam, target, pts)
                if c:
                    ok.append((c[1], c[0], cam))
    ok.sort(key=lambda e: e[0])
    pairs = []
    for i in range(min(len(ok), 400)):
        for j in range(i + 1, min(len(ok), 400)):
            a, b = ok[i][2] - target, ok[j][2] - target
            ang = math.degrees(math.acos(a.dot(b) / np.linalg.norm(a) / np.linalg.norm(b)))
            if 70.0 <= ang <= 110.0:
                pairs.append((max(ok[i][0], ok[j][0]), ang, ok[i], ok[j]))
    pairs.sort(key=lambda p: p[0])
    return len(ok), pairs


def main():
    pts = flights()
    target = (pts.min(0) + pts.max(0)) / 2
    print("flight envelope", pts.min(0).round(2), "to", pts.max(0).round(2), "target", target.round(2))
    n, pairs = best_pairs(pts, target)
    print(f"{n} cameras pass; best pairs (larger mean distance, ray angle, A, B, image used):")
    for d, ang, a, b in pairs[:5]:
        print(f"  {d:.2f} m  {ang:.0f} deg  A {a[2].round(2)}  B {b[2].round(2)}  {a[1]:.2f} / {b[1]:.2f}")


if __name__ == "__main__":
    main()
