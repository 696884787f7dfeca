"""``tourguide tour``: run a tour with any speech input and any body.

``--mic`` chooses what the chair hears: ``sim`` (the simulated guide's lines as text),
``sim-audio`` (the same lines synthesized with espeak-ng and passed through SAD + ASR + NLU),
``text`` (typed), ``script:FILE`` (timed lines), ``wav:FILE`` or ``mic`` (audio). ``--body`` is
``sim`` (a built-in or YAML tour on the simulator; needed by the ``sim`` inputs), ``text`` (a
chair that does not move, with the text stages) or ``log`` (replay a CARMEN log / ROS bag).
The transcript is printed at the end (``--transcript FILE`` writes it as JSON lines).
"""

from __future__ import annotations

import argparse
import sys
import time as _time

import numpy as np

from ...robot.clock import VirtualClock, WallClock
from ...robot.messages import Utterance
from ..cli import UserError
from ..speech.base import SOURCE_SPECS, SPEAKER_SPECS, UtteranceSource, make_source, make_speaker


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--mic", default="sim", metavar="SPEC", help=f"speech input: {', '.join(SOURCE_SPECS)}"
    )
    parser.add_argument(
        "--body", choices=["sim", "text", "log"], default="sim", help="the chair (default: sim)"
    )
    parser.add_argument(
        "--tour", default="care_home", help="built-in tour name or tour YAML (sim body)"
    )
    parser.add_argument("--log", metavar="FILE", help="CARMEN log or ROS 1 bag (log body)")
    parser.add_argument(
        "--speaker", default="text", help=f"the chair's voice: {', '.join(SPEAKER_SPECS)}"
    )
    parser.add_argument("--seed", type=int, default=None, help="override the tour's seed")
    parser.add_argument("--max-time", type=float, default=None, metavar="S", help="time limit")
    parser.add_argument(
        "--realtime", action="store_true", help="pace the loop to wall time (sim/log body)"
    )
    parser.add_argument("--transcript", metavar="FILE", help="write the transcript (JSON lines)")
    parser.add_argument("--quiet", action="store_true", help="do not print the transcript")


class GuideLineSource(UtteranceSource):
    """The simulated guide's lines released when the guide *starts* saying them (so the
    synthesized audio begins at the right time; the recognizer then takes as long as the
    speech lasts). Reads the guide's outbox like the simulator's ``SimGuideSource``."""

    name = "sim"

    def __init__(self, guide) -> None:
        super().__init__()
        self.guide = guide

    def poll(self, now: float) -> list[Utterance]:
        out = []
        box = self.guide.outbox
        while box and box[0].start <= now + 1e-9:
            line = box.popleft()
            if line.heard.strip():
                out.append(
                    Utterance(
                        line.heard,
                        intent="",
                        source="sim",
                        start_time=line.start,
                        end_time=line.end,
                    )
                )
        return out

    @property
    def exhausted(self) -> bool:
        return False


def _world_vocabulary(config, world) -> None:
    """``speech.vocabulary`` "auto"/"world" on a simulated body: the recognizer listens for the
    world's room and object names (the building's own), unless lists are configured."""
    from ..speech.speech_grammar import normalize_names

    sc = config.setdefault("speech", {})
    if str(sc.get("vocabulary", "auto")) not in ("auto", "world"):
        return
    if sc.get("vocabulary_places") or sc.get("vocabulary_objects"):
        return
    sc["vocabulary_places"] = list(normalize_names(world.rooms))
    sc["vocabulary_objects"] = list(normalize_names(world.objects))


def _sim_session(args, config, speaker):
    from ...sim.guide import GuidePlugin, SimGuideSource
    from ...sim.scenario import build_sim
    from ...sim.tour import load_tour
    from ..session import Session
    from ..speech.pipeline import SynthesizedSpeechSource

    try:
        tour = load_tour(args.tour)
    except (OSError, ValueError) as exc:
        raise UserError(f"--tour {args.tour}: {exc}") from exc
    seed = tour.seed if args.seed is None else args.seed
    rng = np.random.default_rng(seed)
    body, guide = build_sim(tour, config, rng)
    config.setdefault("loop", {})["seed"] = seed
    clock = VirtualClock()
    spec = args.mic.strip()
    _world_vocabulary(config, body.world)
    if spec == "sim":
        source = SimGuideSource(guide)
    elif spec == "sim-audio":
        source = SynthesizedSpeechSource(
            GuideLineSource(guide), config, rng=np.random.default_rng(seed + 7)
        )
    else:
        source = make_source(spec, config, clock=clock)
    session = Session(
        config,
        body,
        source=source,
        speaker=speaker,
        clock=clock,
        rng=np.random.default_rng(seed + 1),
        extra_plugins=[("sim.guide", GuidePlugin(guide))],
        realtime=args.realtime,
    )
    limit = tour.max_time if args.max_time is None else args.max_time
    return session, guide, limit


def _text_session(args, config, speaker):
    from ...robot.body import TextBody
    from ..session import Session
    from ..text_stages import text_config, text_stage_plugins

    if args.mic.strip().startswith("sim"):
        raise UserError(f"--mic {args.mic} needs the simulated guide: use --body sim")
    config = text_config(config)
    body = TextBody()
    _guide, plugins = text_stage_plugins(body)
    clock = WallClock() if args.mic in ("mic", "text") else VirtualClock()
    source = make_source(args.mic, config, clock=clock)
    session = Session(
        config,
        body,
        source=source,
        speaker=speaker,
        clock=clock,
        extra_plugins=plugins,
        realtime=args.mic in ("mic", "text"),
    )
    return session, None, args.max_time


def _log_session(args, config, speaker):
    from ...robot.log_body import LogBody
    from ..session import Session

    if not args.log:
        raise UserError("--body log needs --log FILE (a CARMEN log or ROS 1 bag)")
    if args.mic.strip().startswith("sim"):
        raise UserError(f"--mic {args.mic} needs the simulated guide: use --body sim")
    body = LogBody(args.log, max_duration=args.max_time)
    clock = VirtualClock()
    source = make_source(args.mic, config, clock=clock)
    session = Session(
        config, body, source=source, speaker=speaker, clock=clock, realtime=args.realtime
    )
    return session, None, args.max_time


def run(args: argparse.Namespace) -> int:
    config = args.config
    speaker = make_speaker(args.speaker, config)
    build = {"sim": _sim_session, "text": _text_session, "log": _log_session}[args.body]
    session, guide, limit = build(args, config, speaker)
    printed = 0
    wall0 = _time.perf_counter()
    try:
        while True:
            if not session.step():
                break
            if not args.quiet and args.speaker != "text":
                for line in session.transcript[printed:]:
                    print(line.format(), flush=True)
                printed = len(session.transcript)
            if guide is not None:
                done = guide.done_since()
                if done is not None and session.now >= done + 10.0:
                    break
            if limit is not None and session.now >= limit:
                break
            src = session.source
            if guide is None and src is not None and getattr(src, "exhausted", False):
                session.advance(3.0)  # let the dialog answer the last line
                break
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
    finally:
        session.close()
    if not args.quiet and args.speaker != "text":
        for line in session.transcript[printed:]:
            print(line.format())
    elif not args.quiet:
        for line in session.transcript:
            if line.who != "robot":
                print(line.format())
    if args.transcript:
        session.write_transcript(args.transcript)
    log = getattr(session.source, "log", None)
    wall = _time.perf_counter() - wall0
    tags = getattr(session.dialog, "tags", [])
    print(
        f"tour: {session.now:.1f} s simulated in {wall:.1f} s wall; {len(tags)} tag(s): "
        + ", ".join(getattr(t, "label", str(t)) for t in tags),
        file=sys.stderr,
    )
    if log:
        heard = sum(1 for r in log if r.utterance is not None)
        print(f"speech: {len(log)} segment(s) detected, {heard} recognized", file=sys.stderr)
    return 0
