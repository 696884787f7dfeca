"""Trajectory files and the error metrics of the SLAM benchmarks.

- TUM trajectory format: one line per pose, ``timestamp x y z qx qy qz qw`` (planar: z, qx, qy
  are 0; qz = sin(theta/2), qw = cos(theta/2)); ``#`` starts a comment.
- Relations files of Kümmerle et al. 2009 ("On measuring the accuracy of SLAM algorithms"):
  one relation per line, ``t1 t2 x y z roll pitch yaw``, the pose of the robot at t2 in the
  frame of the robot at t1.
- :func:`score_relations`: for each relation, the trajectory's poses at t1 and t2 (the pose
  with that timestamp within ``tolerance`` seconds; otherwise, when ``interpolate`` is on,
  linear interpolation between the two neighbouring poses, counted in ``interpolated``), the
  relative pose in the frame of t1, and its error against the reference: translational error
  = norm of the position difference (m), rotational = |wrapped yaw difference| (rad).
- :func:`ate_rmse`: absolute trajectory error after the least-squares rigid alignment (Horn /
  Umeyama, no scale) of the estimate onto the ground truth, at matching timestamps.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...robot.messages import Pose2D, wrap_angle

__all__ = [
    "TrajectoryFormatError",
    "write_tum",
    "read_tum",
    "read_relations",
    "score_relations",
    "RelationScore",
    "ate_rmse",
    "align_rigid",
]


class TrajectoryFormatError(ValueError):
    """A trajectory or relations file is malformed (message names file and line)."""


def write_tum(path: str | Path, poses: Iterable[tuple[float, Pose2D]]) -> int:
    """Write (time, pose) pairs as a TUM trajectory; returns the number of lines."""
    n = 0
    with Path(path).open("w", encoding="utf-8") as out:
        out.write("# timestamp x y z qx qy qz qw\n")
        for t, p in poses:
            out.write(
                f"{t:.6f} {p.x:.6f} {p.y:.6f} 0 0 0 "
                f"{math.sin(p.theta / 2):.9f} {math.cos(p.theta / 2):.9f}\n"
            )
            n += 1
    return n


def _rows(path: Path, width: int, what: str) -> np.ndarray:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise TrajectoryFormatError(f"{path}: cannot read {what}: {exc.strerror}") from exc
    rows = []
    for i, line in enumerate(lines, start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        fields = s.replace(",", " ").split()
        if len(fields) < width:
            raise TrajectoryFormatError(
                f"{path}:{i}: expected {width} numbers in a {what} line, got {len(fields)}"
            )
        try:
            values = [float(v) for v in fields[:width]]
        except ValueError:
            raise TrajectoryFormatError(f"{path}:{i}: not a number in {s!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise TrajectoryFormatError(f"{path}:{i}: value not finite in {s!r}")
        rows.append(values)
    if not rows:
        raise TrajectoryFormatError(f"{path}: no {what} lines")
    return np.array(rows)


def read_tum(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(times (N,), poses (N×3: x, y, yaw)) of a TUM file, sorted by time."""
    rows = _rows(Path(path), 8, "TUM trajectory")
    qx, qy, qz, qw = rows[:, 4], rows[:, 5], rows[:, 6], rows[:, 7]
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy**2 + qz**2))
    order = np.argsort(rows[:, 0], kind="stable")
    return rows[order, 0], np.column_stack([rows[:, 1], rows[:, 2], yaw])[order]


def read_relations(path: str | Path) -> np.ndarray:
    """Relations as an N×5 array: t1, t2, dx, dy, dyaw."""
    rows = _rows(Path(path), 8, "relations")
    return rows[:, [0, 1, 2, 3, 7]]


@dataclass(frozen=True)
class RelationScore:
    """Mean/std translational (m) and rotational (rad) relation errors, relations matched,
    relations in the file, and how many needed interpolation."""

    trans_mean: float
    trans_std: float
    rot_mean: float
    rot_std: float
    matched: int
    total: int
    interpolated: int

    def as_dict(self) -> dict[str, float]:
        return {
            "trans_mean_m": self.trans_mean,
            "trans_std_m": self.trans_std,
            "rot_mean_deg": math.degrees(self.rot_mean),
            "rot_std_deg": math.degrees(self.rot_std),
            "matched": float(self.matched),
            "total": float(self.total),
            "interpolated": float(self.interpolated),
        }


def _pose_at(
    times: np.ndarray, poses: np.ndarray, t: float, tolerance: float, interpolate: bool
) -> tuple[np.ndarray | None, bool]:
    i = int(np.searchsorted(times, t))
    best = None
    for j in (i - 1, i):
        if 0 <= j < len(times) and abs(times[j] - t) <= tolerance:
            if best is None or abs(times[j] - t) < abs(times[best] - t):
                best = j
    if best is not None:
        return poses[best], False
    if not interpolate or i == 0 or i >= len(times):
        return None, False
    t0, t1 = times[i - 1], times[i]
    f = (t - t0) / (t1 - t0)
    a, b = poses[i - 1], poses[i]
    yaw = a[2] + f * wrap_angle(b[2] - a[2])
    return np.array([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), yaw]), True


def score_relations(
    times: np.ndarray,
    poses: np.ndarray,
    relations: np.ndarray,
    tolerance: float = 1e-3,
    interpolate: bool = True,
) -> RelationScore:
    """Score a trajectory (times, N×3 poses) against relations (N×5); see the module doc."""
    times = np.asarray(times, dtype=float)
    poses = np.asarray(poses, dtype=float)
    et, er = [], []
    interp = 0
    for t1, t2, dx, dy, dyaw in relations:
        p1, i1 = _pose_at(times, poses, t1, tolerance, interpolate)
        p2, i2 = _pose_at(times, poses, t2, tolerance, interpolate)
        if p1 is None or p2 is None:
            continue
        interp += int(i1 or i2)
        rel = Pose2D(*p1).between(Pose2D(*p2))
        et.append(math.hypot(rel.x - dx, rel.y - dy))
        er.append(abs(wrap_angle(rel.theta - dyaw)))
    if not et:
        return RelationScore(math.nan, math.nan, math.nan, math.nan, 0, len(relations), 0)
    et_a, er_a = np.array(et), np.array(er)
    return RelationScore(
        float(et_a.mean()),
        float(et_a.std()),
        float(er_a.mean()),
        float(er_a.std()),
        len(et),
        len(relations),
        interp,
    )


def align_rigid(est: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R 2×2, t 2) minimizing Σ |R est_i + t - ref_i|² (Umeyama without scale)."""
    mu_e, mu_r = est.mean(axis=0), ref.mean(axis=0)
    h = (est - mu_e).T @ (ref - mu_r)
    u, _s, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, d]) @ u.T
    return r, mu_r - r @ mu_e


def ate_rmse(est_xy: np.ndarray, ref_xy: np.ndarray, align: bool = True) -> float:
    """RMSE (m) of positions after rigid alignment (rows correspond)."""
    est = np.asarray(est_xy, dtype=float).reshape(-1, 2)
    ref = np.asarray(ref_xy, dtype=float).reshape(-1, 2)
    if len(est) != len(ref) or len(est) == 0:
        raise ValueError("ate_rmse: need the same, non-zero number of estimated and true points")
    if align and len(est) >= 2:
        r, t = align_rigid(est, ref)
        est = est @ r.T + t
    return float(np.sqrt(np.mean(np.sum((est - ref) ** 2, axis=1))))
