"""``tourguide bench``: the scenario set, the metric registries and the one table.

Two registries, one line per entry (later issues add theirs):

- ``TOUR_METRICS``: name → "module:function"; ``function(run: TourRun) -> dict[str, float]``
  computed from one finished simulated tour (session, ground truth, world, timings);
- ``STANDALONE``: name → "module:function"; ``function(quick: bool) -> dict[str, float]``
  for benchmarks on data sets or of one component (the simulator's speed, SLAM relations,
  segmentation maps, ASR sentences).

``run_bench`` plays the built-in tours and ``procedural`` seeded procedural tours, computes
every registered metric, and returns {scenario: {metric: value}} plus a "standalone"
column; ``format_table`` prints metrics as rows and scenarios as columns.
"""

from __future__ import annotations

import importlib
import statistics
import sys
import time
from typing import Any

__all__ = [
    "TOUR_METRICS",
    "STANDALONE",
    "compute_tour_metrics",
    "sim_speed",
    "run_bench",
    "format_table",
    "scenarios",
]

#: name → "module:function(run) -> dict[str, float]"
TOUR_METRICS: dict[str, str] = {
    "sim": "tourguide.sim.metrics:tour_metrics",
    "segmentation": "tourguide.plugins.segmentation.bench:tour_metrics",
    "slam": "tourguide.plugins.slam.bench:tour_slam_metrics",
    "tracking": "tourguide.plugins.tracking.simbench:tour_metrics",
}

#: name → "module:function(quick: bool) -> dict[str, float]"
STANDALONE: dict[str, str] = {
    "sim_speed": "tourguide.sim.bench:sim_speed",
    "grounding": "tourguide.plugins.grounding.bench:grounding_bench",
    "scene": "tourguide.plugins.grounding.bench:scene_bench",
    "tracking_bag": "tourguide.plugins.tracking.bench:bag_clear_mot",
    "tracking_corridor": "tourguide.plugins.tracking.bench:corridor_follow",
    "tracking_replay": "tourguide.plugins.tracking.simbench:replay_benchmark",
    "tracking_tours": "tourguide.plugins.tracking.simbench:tour_set_benchmark",
    "navigation": "tourguide.plugins.navigation.bench:nav_bench",
    "grammar": "tourguide.grammars.bench:grammar_bench",
    "asr_sentence_acc": "tourguide.dialog.speech.bench:sentence_accuracy",
    "asr_false_accept": "tourguide.dialog.speech.bench:false_accept",
    "asr_latency": "tourguide.dialog.speech.bench:latency",
    "seg_maps": "tourguide.plugins.segmentation.bench:dataset_benchmark",
    "seg_worlds": "tourguide.plugins.segmentation.bench:worlds_benchmark",
    "seg_runtime": "tourguide.plugins.segmentation.bench:runtime_benchmark",
    "slam_relations": "tourguide.plugins.slam.bench:relations_benchmark",
}


def _load(target: str):
    module, _, attr = target.partition(":")
    return getattr(importlib.import_module(module), attr)


def compute_tour_metrics(run, names: list[str] | None = None) -> dict[str, float]:
    """Every registered tour metric of ``run`` (a failing metric is reported on stderr)."""
    out: dict[str, float] = {}
    for name, target in TOUR_METRICS.items():
        if names and name not in names:
            continue
        try:
            out.update({k: float(v) for k, v in _load(target)(run).items()})
        except Exception as exc:  # one broken metric must not hide the others
            print(
                f"tourguide bench: metric {name!r} failed: {type(exc).__name__}: {exc}",
                file=sys.stderr,
            )
    return out


def sim_speed(quick: bool) -> dict[str, float]:
    """The simulator alone: the chair (oracle follower), the guide walking the care-home tour
    and its pedestrians, both lidars at 40 Hz with 1081 beams. Steps 15 minutes of sensor
    data (``quick``: 2 minutes) three times (seeds 100-102) and reports the medians of
    ``sim_realtime_factor`` (simulated s per s of this process's CPU time spent in
    ``SimBody.read``, i.e. the simulator alone: the one-core figure, honest on a shared,
    loaded machine), ``sim_loop_realtime_factor`` (the same with the oracle controller's CPU
    time included), ``sim_realtime_factor_wall`` (simulated s per wall s of the whole loop)
    and ``sim_frame_ms`` (wall ms per frame). Single-threaded: numba kernels and
    numpy on one core (OpenBLAS/OMP threads are 1)."""
    import numpy as np

    from .body import SimBody
    from .scenario import OracleFollower, build_sim
    from .tour import load_tour

    tour = load_tour("care_home")
    seconds = 120.0 if quick else 900.0
    repeats = 3
    factors, frame_ms, cpu_factors, loop_factors = [], [], [], []
    for rep in range(repeats):
        rng = np.random.default_rng(100 + rep)
        body, guide = build_sim(tour, None, rng)
        assert isinstance(body, SimBody)
        guide.settings.listen = False
        oracle = OracleFollower()
        body.read()  # compile / warm the kernels outside the timing
        n = int(seconds * body.settings.rate_hz)
        t0, c0 = time.perf_counter(), time.process_time()
        sim_cpu = 0.0
        for _ in range(n):
            a = time.process_time()
            body.read()
            sim_cpu += time.process_time() - a
            body.send(
                oracle.command(
                    body.pose, guide, body.bumped, body.world, body.agents[1:], (body.v, body.w)
                )
            )
        wall = time.perf_counter() - t0
        cpu = time.process_time() - c0
        factors.append(n * body.dt / wall)
        cpu_factors.append(n * body.dt / sim_cpu)
        loop_factors.append(n * body.dt / cpu)
        frame_ms.append(wall / n * 1000)
    return {
        "sim_realtime_factor": statistics.median(cpu_factors),
        "sim_realtime_factor_wall": statistics.median(factors),
        "sim_loop_realtime_factor": statistics.median(loop_factors),
        "sim_frame_ms": statistics.median(frame_ms),
        "sim_seconds_simulated": seconds,
    }


def scenarios(quick: bool, procedural: int) -> list[tuple[str, Any]]:
    """(name, TourScript) of the built-in tours and ``procedural`` procedural ones."""
    from .procedural import procedural_tour
    from .tour import load_tour

    out = [("care_home", load_tour("care_home")), ("office", load_tour("office"))]
    for seed in range(procedural):
        out.append(
            (f"proc{seed}", procedural_tour(seed, n_rooms=8 if quick else 12, pedestrians=3))
        )
    return out


def run_bench(
    quick: bool = False,
    only: list[str] | None = None,
    procedural: int | None = None,
    config: dict[str, Any] | None = None,
    progress: bool = True,
) -> dict[str, dict[str, float]]:
    """Run the scenario set and the standalone benchmarks; {column: {metric: value}}.

    ``only`` restricts to these registry names (tour metrics or standalone); the tours are
    not run when only standalone names are asked for.
    """
    from .scenario import run_tour

    if procedural is None:
        procedural = 1 if quick else 3
    results: dict[str, dict[str, float]] = {}
    tour_names = [n for n in TOUR_METRICS if not only or n in only]
    if tour_names:
        for name, tour in scenarios(quick, procedural):
            if progress:
                print(f"tourguide bench: tour {name}", file=sys.stderr)
            max_time = 240.0 if quick else None
            run = run_tour(tour, config, progress=progress, max_time=max_time)
            results[name] = compute_tour_metrics(run, tour_names)
    alone: dict[str, float] = {}
    for name, target in STANDALONE.items():
        if only and name not in only:
            continue
        if progress:
            print(f"tourguide bench: {name}", file=sys.stderr)
        try:
            alone.update({k: float(v) for k, v in _load(target)(quick).items()})
        except Exception as exc:
            print(f"tourguide bench: {name!r} failed: {type(exc).__name__}: {exc}", file=sys.stderr)
    if alone:
        results["standalone"] = alone
    return results


def format_table(results: dict[str, dict[str, float]]) -> str:
    """Metrics as rows, scenarios as columns ("-" where a column has no value)."""
    cols = list(results)
    metrics: list[str] = []
    for c in cols:
        for m in results[c]:
            if m not in metrics:
                metrics.append(m)
    width = max([len(m) for m in metrics] + [6])
    cw = max([len(c) for c in cols] + [10])
    lines = ["metric".ljust(width) + "  " + "  ".join(c.rjust(cw) for c in cols)]
    lines.append("-" * len(lines[0]))
    for m in metrics:
        cells = []
        for c in cols:
            v = results[c].get(m)
            cells.append(("-" if v is None else f"{v:.4g}").rjust(cw))
        lines.append(m.ljust(width) + "  " + "  ".join(cells))
    return "\n".join(lines)
