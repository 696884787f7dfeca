"""Monte Carlo localization on a saved map (thesis §3.4.3; Thrun, Burgard & Fox ch. 8).

Particles are map-frame poses (x, y, θ) with log-weights. Per update:

- *motion*: the odometry change since the last update, decomposed into (rot1, trans, rot2)
  and sampled per particle with the ``alpha`` noise of the odometry motion model;
- *sensor*: a likelihood field. The distance d from each map cell to the nearest occupied
  cell is turned once into log p(z) = log(z_hit · N(d; σ) + z_rand / r_max) (a lookup table
  over the grid); a scan's subsampled beam end points (front and rear lidars, through their
  mounts) are carried into the map by every particle at once (P×B arrays) and their
  log-likelihoods summed and tempered by ``beam_weight`` (beams are not independent);
- *resampling*: low-variance resampling when the effective sample size falls below half.

Global relocalization (kidnapped chair): the mean per-beam likelihood of the scan under the
estimate is tracked with a short and a long exponential average (augmented MCL, w_fast /
w_slow). When the fast average falls well below the slow one — or below an absolute floor —
for ``lost_updates`` updates in a row, the filter restarts with ``global_particles`` poses
drawn uniformly over the traversable cells, and shrinks back to ``particles`` once the
cloud has converged (spread below ``converged_spread`` with a scan fit of at least
``converged_fit``; a tight cloud that fits badly sits on a look-alike place and restarts
again). A restart remembers the last estimate made before the fit went bad: ``keep_fraction``
of the new particles are drawn around it and, until convergence, the weights carry a prior
around it (``prior_floor`` + a Gaussian of ``prior_sigma``): people crowding the lidars
spoil the fit without moving the chair, and a plain uniform restart then settles in a
look-alike room as often as not. ``uncertain`` is true while the estimate's spread exceeds
``uncertain_spread`` (m) or after a restart until convergence: navigation pauses then.

All randomness comes from the generator given at construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ...robot.mapio import OccupancyGrid
from ...robot.messages import LaserScan, Pose2D, wrap_angle

__all__ = ["MCLParams", "MonteCarloLocalizer", "subsample_beams"]


@dataclass(frozen=True)
class MCLParams:
    """MCL parameters (m, rad, counts; see the module docstring)."""

    particles: int = 300
    global_particles: int = 20000
    beams: int = 60
    sigma_hit: float = 0.1
    z_hit: float = 0.9
    z_rand: float = 0.1
    beam_weight: float = 0.2
    alpha1: float = 0.05
    alpha2: float = 0.02
    alpha3: float = 0.05
    alpha4: float = 0.02
    init_sigma_xy: float = 0.2
    init_sigma_theta: float = 0.1
    update_min_dist: float = 0.05
    update_min_angle: float = 0.05
    update_max_interval_s: float = 0.5
    alpha_slow: float = 0.02
    alpha_fast: float = 0.3
    lost_ratio: float = 0.4
    lost_floor: float = 0.3
    lost_updates: int = 6
    uncertain_spread: float = 0.5
    converged_spread: float = 0.3
    converged_fit: float = 0.5
    clearance: float = 0.3
    keep_fraction: float = 0.1
    keep_sigma_xy: float = 0.3
    keep_sigma_theta: float = 0.2
    prior_sigma: float = 1.0
    prior_floor: float = 0.01


def subsample_beams(scans: tuple[LaserScan, ...] | list[LaserScan], count: int) -> np.ndarray:
    """About ``count`` valid beam end points (N×2, m, robot frame) spread evenly over all
    ``scans`` by beam index."""
    pts = [s.points_robot() for s in scans]
    allp = np.vstack(pts) if pts else np.zeros((0, 2))
    if len(allp) <= count:
        return allp
    idx = np.linspace(0, len(allp) - 1, count).round().astype(int)
    return allp[idx]


class MonteCarloLocalizer:
    """A particle filter on ``grid`` (see the module docstring); ``rng`` a numpy Generator."""

    def __init__(self, grid: OccupancyGrid, params: MCLParams, rng: np.random.Generator) -> None:
        self.grid = grid
        self.p = params
        self.rng = rng
        occ = grid.occupied()
        res = grid.resolution
        d = ndimage.distance_transform_edt(~occ) * res if occ.any() else np.full(grid.shape, 1e3)
        r_max = 30.0
        lik = params.z_hit * np.exp(-0.5 * (d / params.sigma_hit) ** 2) + params.z_rand / r_max
        # normalise so a perfect hit scores 0 and a random return a fixed negative value
        self.loglik = np.log(lik / (params.z_hit + params.z_rand / r_max)).astype(np.float32)
        self.log_miss = float(
            np.log((params.z_rand / r_max) / (params.z_hit + params.z_rand / r_max))
        )
        self._inv_res = 1.0 / res
        self._ox, self._oy = grid.origin.x, grid.origin.y
        if abs(grid.origin.theta) > 1e-9:
            raise ValueError("MCL: maps with a rotated origin are not supported")
        clear = ndimage.distance_transform_edt(grid.free()) * res
        self._free_cells = np.argwhere(clear >= params.clearance)
        if len(self._free_cells) == 0:
            self._free_cells = np.argwhere(grid.free())
        self.x = np.zeros(0)
        self.y = np.zeros(0)
        self.th = np.zeros(0)
        self.logw = np.zeros(0)
        self.w_slow = 0.0
        self.w_fast = 0.0
        self.fit = 0.0
        self._lost_count = 0
        self._global = False
        self._prior: Pose2D | None = None
        self._before: Pose2D | None = None
        self._last_good: Pose2D | None = None
        self._last_odom: Pose2D | None = None
        self._acc_dist = 0.0
        self._acc_angle = 0.0
        self._last_update_time = -math.inf
        self.restarts = 0
        self.updates = 0

    # ------------------------------------------------------------------ initialisation
    @property
    def initialized(self) -> bool:
        return len(self.x) > 0

    def init_pose(self, pose: Pose2D, odom: Pose2D | None = None) -> None:
        """Seed the cloud around ``pose`` (map frame) with the initial sigmas."""
        n, p = self.p.particles, self.p
        self.x = pose.x + self.rng.normal(0.0, p.init_sigma_xy, n)
        self.y = pose.y + self.rng.normal(0.0, p.init_sigma_xy, n)
        self.th = pose.theta + self.rng.normal(0.0, p.init_sigma_theta, n)
        self.logw = np.zeros(n)
        self._global = False
        self._prior: Pose2D | None = None
        self._before: Pose2D | None = None
        self._last_good: Pose2D | None = None
        self._lost_count = 0
        self.w_slow = self.w_fast = 0.0
        if odom is not None:
            self._last_odom = odom

    def init_global(self, odom: Pose2D | None = None, keep: Pose2D | None = None) -> None:
        """Restart with ``global_particles`` poses uniform over the traversable cells; with
        ``keep`` (the estimate before a restart on a bad fit) ``keep_fraction`` of them are
        drawn around it instead: when the fit was bad because people crowd the lidars, the
        chair has not moved and the cloud comes back where it was rather than on a
        look-alike place (the office's row of identical rooms); a real kidnapping still
        wins through the uniform part."""
        n = self.p.global_particles
        k = self.rng.integers(0, len(self._free_cells), n)
        cells = self._free_cells[k].astype(float)
        res = self.grid.resolution
        self.x = self._ox + (cells[:, 1] + self.rng.random(n)) * res
        self.y = self._oy + (cells[:, 0] + self.rng.random(n)) * res
        self.th = self.rng.uniform(-math.pi, math.pi, n)
        self._prior = keep
        m = int(n * self.p.keep_fraction) if keep is not None else 0
        if m > 0:
            assert keep is not None
            self.x[:m] = keep.x + self.rng.normal(0.0, self.p.keep_sigma_xy, m)
            self.y[:m] = keep.y + self.rng.normal(0.0, self.p.keep_sigma_xy, m)
            self.th[:m] = keep.theta + self.rng.normal(0.0, self.p.keep_sigma_theta, m)
        self.logw = np.zeros(n)
        self._global = True
        self._lost_count = 0
        self.restarts += 1
        if odom is not None:
            self._last_odom = odom

    # ------------------------------------------------------------------ estimate
    def weights(self) -> np.ndarray:
        w = np.exp(self.logw - self.logw.max())
        return w / w.sum()

    def estimate(self) -> Pose2D:
        """The weighted mean pose (circular mean of θ) of the cloud."""
        w = self.weights()
        th = math.atan2(float(w @ np.sin(self.th)), float(w @ np.cos(self.th)))
        return Pose2D(float(w @ self.x), float(w @ self.y), th)

    def spread(self) -> float:
        """Weighted positional standard deviation (m) of the cloud."""
        w = self.weights()
        mx, my = w @ self.x, w @ self.y
        return float(math.sqrt(max(0.0, w @ ((self.x - mx) ** 2 + (self.y - my) ** 2))))

    @property
    def uncertain(self) -> bool:
        return self._global or self.spread() > self.p.uncertain_spread

    # ------------------------------------------------------------------ filter
    def _motion(self, prev: Pose2D, cur: Pose2D) -> None:
        d = prev.between(cur)
        trans = math.hypot(d.x, d.y)
        if trans < 1e-4 and abs(d.theta) < 1e-5:
            return
        # a step under 1 cm (one 40 Hz frame below 0.4 m/s) is too short for its direction
        # to mean anything: taken along the heading (rot1 = 0)
        rot1 = math.atan2(d.y, d.x) if trans > 0.01 else 0.0
        if d.x < 0:  # backwards, at any length: keep rot1 small, translate backwards
            if trans > 0.01:
                rot1 = wrap_angle(rot1 + math.pi)
            trans = -trans
        rot2 = wrap_angle(d.theta - rot1)
        p, n = self.p, len(self.x)
        a1, a2, a3, a4 = p.alpha1, p.alpha2, p.alpha3, p.alpha4
        s_r1 = math.sqrt(a1 * rot1**2 + a2 * trans**2)
        s_t = math.sqrt(a3 * trans**2 + a4 * (rot1**2 + rot2**2))
        s_r2 = math.sqrt(a1 * rot2**2 + a2 * trans**2)
        r1 = rot1 + self.rng.normal(0.0, s_r1 + 1e-6, n)
        t = trans + self.rng.normal(0.0, s_t + 1e-6, n)
        r2 = rot2 + self.rng.normal(0.0, s_r2 + 1e-6, n)
        self.x = self.x + t * np.cos(self.th + r1)
        self.y = self.y + t * np.sin(self.th + r1)
        self.th = self.th + r1 + r2
        self._acc_dist += abs(trans)
        self._acc_angle += abs(d.theta)

    def scan_loglik(self, beams: np.ndarray) -> np.ndarray:
        """Per-particle summed log-likelihood (P,) of robot-frame beam end points (B×2)."""
        c, s = np.cos(self.th)[:, None], np.sin(self.th)[:, None]
        bx, by = beams[None, :, 0], beams[None, :, 1]
        gx = self.x[:, None] + c * bx - s * by
        gy = self.y[:, None] + s * bx + c * by
        col = np.floor((gx - self._ox) * self._inv_res).astype(np.int32)
        row = np.floor((gy - self._oy) * self._inv_res).astype(np.int32)
        h, w = self.loglik.shape
        ok = (row >= 0) & (row < h) & (col >= 0) & (col < w)
        ll = np.full(gx.shape, self.log_miss, dtype=np.float32)
        ll[ok] = self.loglik[row[ok], col[ok]]
        return ll.sum(axis=1, dtype=np.float64)

    def update(
        self, time: float, odom: Pose2D, scans: tuple[LaserScan, ...] | list[LaserScan]
    ) -> bool:
        """Propagate by the odometry change and, when the chair moved enough (or enough time
        passed), weigh by the scans and resample. Returns True when a sensor update ran."""
        if not self.initialized:
            raise RuntimeError("MCL: initialize with init_pose or init_global first")
        if self._last_odom is not None:
            self._motion(self._last_odom, odom)
        self._last_odom = odom
        p = self.p
        due = (
            self._acc_dist >= p.update_min_dist
            or self._acc_angle >= p.update_min_angle
            or time - self._last_update_time >= p.update_max_interval_s
        )
        if not due or not scans:
            return False
        beams = subsample_beams(scans, p.beams)
        if len(beams) < 5:
            return False
        self._acc_dist = self._acc_angle = 0.0
        self._last_update_time = time
        self.updates += 1
        ll = self.scan_loglik(beams)
        self.logw = self.logw + p.beam_weight * ll
        self.logw -= self.logw.max()
        # scan fit: mean per-beam likelihood (0..1) of the scan, averaged over the weighted
        # cloud (how well the estimate explains what the lidars see)
        per_beam = np.exp(ll / len(beams))
        self.fit = float(self.weights() @ per_beam)
        self._track_health()
        w = self.weights()
        if self._global and self._prior is not None and self.p.prior_floor < 1.0:
            # until it converges, a restart on a bad fit favours the estimate before it
            # (floor + Gaussian of prior_sigma m): a crowd-blinded scan fits everywhere
            # equally badly and resampling would otherwise scatter the cloud over
            # look-alike rooms; a real kidnapping's good fit outweighs the factor of 20
            d2 = (self.x - self._prior.x) ** 2 + (self.y - self._prior.y) ** 2
            fl = self.p.prior_floor
            w = w * (fl + (1.0 - fl) * np.exp(-0.5 * d2 / self.p.prior_sigma**2))
            w = w / w.sum()
        n_eff = 1.0 / float(np.sum(w**2))
        if n_eff < 0.5 * len(w) or self._global:
            self._resample(w)
        return True

    def _track_health(self) -> None:
        p = self.p
        if self.w_slow == 0.0:
            self.w_slow = self.w_fast = self.fit
        self.w_slow += p.alpha_slow * (self.fit - self.w_slow)
        self.w_fast += p.alpha_fast * (self.fit - self.w_fast)
        if self._global:
            return
        bad = self.w_fast < p.lost_ratio * self.w_slow or self.w_fast < p.lost_floor
        self._lost_count = self._lost_count + 1 if bad else 0
        if self._lost_count == 1:
            self._last_good = self._before  # the estimate before the fit went bad
        if not bad:
            self._before = self.estimate()
        if self._lost_count >= p.lost_updates:
            self.init_global(keep=self._last_good)
            self.w_slow = self.w_fast = 0.0

    def _resample(self, w: np.ndarray) -> None:
        p = self.p
        n = len(w)
        if self._global:
            spread = self.spread()
            if spread < p.converged_spread and self.fit >= p.converged_fit:
                self._global = False
                self._prior = None
                n = p.particles
                self.w_slow = self.w_fast = 0.0
            elif spread < p.converged_spread:
                # converged on a pose that does not explain the scan: a look-alike place,
                # or people crowding the lidars (then the chair is still where it was)
                self.init_global(keep=self._last_good)
                return
            else:
                n = max(p.particles, int(n * 0.8))
        else:
            n = p.particles
        # low-variance resampling
        positions = (self.rng.random() + np.arange(n)) / n
        idx = np.searchsorted(np.cumsum(w), positions)
        idx = np.minimum(idx, len(w) - 1)
        jitter = 0.01 if not self._global else 0.05
        self.x = self.x[idx] + self.rng.normal(0.0, jitter, n)
        self.y = self.y[idx] + self.rng.normal(0.0, jitter, n)
        self.th = self.th[idx] + self.rng.normal(0.0, jitter, n)
        self.logw = np.zeros(n)
