"""``tourguide navigate``: navigation mode from a saved map bundle.

``--map DIR`` is the bundle (``bundle.json`` + floors); ``--body sim`` drives the simulated
chair in ``--world`` (built-in name or world.yaml: the world the bundle was built from), ``--body
text`` a chair that does not move (dialog only). The chair's starting pose (``--start x,y,theta``,
default the world's start) seeds Monte Carlo localization. A tour's bundle is in the tour's
SLAM frame: ``--anchor X,Y,THETA`` (or ``auto``: from the run folder) places it in the world. ``--mic`` picks the utterance
source (``text``: typed lines, ``script:FILE``, ``mic``, ``wav:FILE``). ``--max-time`` bounds
the run (s of loop time). A missing or inconsistent bundle is an error naming the file.
"""

from __future__ import annotations

import argparse
import logging

import numpy as np

from ...robot.body import TextBody
from ...robot.messages import Pose2D
from ...robot.semantic_map import BundleFormatError, load_bundle
from ..cli import UserError

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--map", metavar="DIR", required=True, help="the map bundle folder")
    parser.add_argument("--body", choices=["sim", "text"], default="sim", help="the chair")
    parser.add_argument("--world", default="care_home", help="sim body: world name or file")
    parser.add_argument("--start", metavar="X,Y,THETA", help="starting pose (map frame)")
    parser.add_argument(
        "--anchor",
        metavar="X,Y,THETA",
        help="sim body: the world pose of the bundle's map frame (a tour's SLAM map: the "
        "tour's start pose; 'auto' reads it from the run folder's groundtruth.jsonl)",
    )
    parser.add_argument("--mic", default="text", help="utterance source (text, script:FILE, mic)")
    parser.add_argument("--max-time", type=float, default=600.0, help="loop seconds to run")
    parser.add_argument("--transcript", metavar="FILE", help="write the transcript here")


def _pose(text: str | None) -> Pose2D | None:
    if not text:
        return None
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError as exc:
        raise UserError(f"--start: expected X,Y,THETA numbers, got {text!r}") from exc
    if len(vals) not in (2, 3):
        raise UserError(f"--start: expected X,Y[,THETA], got {text!r}")
    return Pose2D(vals[0], vals[1], vals[2] if len(vals) == 3 else 0.0)


def run(args: argparse.Namespace) -> int:
    from ..session import Session
    from ..speech.base import SpeechError, make_source

    config = args.config
    try:
        maps = load_bundle(args.map)
    except BundleFormatError as exc:
        raise UserError(f"map bundle: {exc}") from exc
    if not maps:
        raise UserError(f"{args.map}/bundle.json: field 'floors' is empty")
    config["dialog"]["start_mode"] = "navigation"
    disabled = set(config["plugins"].get("disable", [])) | {"tourguide.slam"}
    config["plugins"]["disable"] = sorted(disabled)
    seed = int(config["loop"].get("seed", 0))
    start = _pose(args.start)
    if args.body == "sim":
        from ...sim.body import SimBody
        from ...sim.world import WorldFormatError

        try:
            body = SimBody.from_world(args.world, config, np.random.default_rng(seed + 1))
        except (WorldFormatError, OSError) as exc:
            raise UserError(f"--world: {exc}") from exc
        anchor = None
        if args.anchor == "auto":
            from ...plugins.navigation.bench import tour_bundle

            try:
                anchor = tour_bundle(args.map)[1]
            except ValueError as exc:
                raise UserError(str(exc)) from exc
        elif args.anchor:
            anchor = _pose(args.anchor)
        if anchor is None and body.world.grid.shape != maps[0].grid.shape:
            raise UserError(
                f"{args.map}: the bundle's map is {maps[0].grid.shape[::-1]} cells (w×h) but "
                f"world {body.world.name!r} is {body.world.grid.shape[::-1]}: wrong --world? "
                "(a tour's bundle needs --anchor)"
            )
        anchor = anchor or Pose2D()
        if start is not None:
            body.pose = anchor.compose(start)
        start = anchor.inverse().compose(body.pose)
    else:
        body = TextBody(pose=start or Pose2D())
    try:
        source = make_source(args.mic, config)
    except SpeechError as exc:
        raise UserError(str(exc)) from exc
    session = Session(config, body, source=source)
    session.dialog.semantic_maps = maps
    nav = session.pm.get_plugin("tourguide.navigation")
    if nav is not None:
        nav.set_maps(maps)
        if start is not None:
            nav.set_initial_pose(start, floor=maps[0].floor)
    printed = 0
    try:
        while session.now < args.max_time and session.step():
            for line in session.transcript[printed:]:
                print(line.format(), flush=True)
            printed = len(session.transcript)
            if nav is not None and nav.last_failure:
                print(f"navigation: {nav.last_failure}", flush=True)
                nav.last_failure = ""
    finally:
        session.close()
        if args.transcript:
            session.write_transcript(args.transcript)
    return 0
