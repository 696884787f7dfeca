"""The grounding benchmark: simulated tours with descriptions of distant places (issue 9).

A tour is driven kinematically through a simulator ``World`` at 1 m/s along planned paths
(``World.plan``), with exact range profiles ray cast at every node (the poses are the true
ones: this measures grounding and questions, not SLAM). The guide tags some rooms on entry
("we are in the kitchen", an egocentric language observation, once two nodes are inside), tags the hallway at the
start, and describes other rooms from afar before (or after) the chair passes them; those
rooms are never tagged, so their labels can only come from the descriptions and the answers.
The question plug-in is asked once per second of tour time; ``truth_answer`` answers from
ground truth (true room centroids, crisp relations: 6 m for near/away, 90° sectors; "next
to" / "across from" a room from the rooms' walls, as ``sim.guide`` judges them), in a
variant flipping 10% of the answers.

The graph's random draws do not depend on the answers, so one run gives both figures: the
groundings with the answers and (answers removed) without questions.

Scenarios: ``seed000_office`` reproduces seed 000's three descriptions in the built-in office
("the lounge is down the hallway", "the elevator lobby is down the hallway", "the lounge is
behind you"); ``procedural_tour(seed)`` makes a tour of a procedural floor with at least three
descriptions of distant places.
"""

from __future__ import annotations

import math
import time as _time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ...robot.messages import Pose2D, SpatialDescription
from .grounding import entropy
from .plugin import GroundingPlugin
from .procedural import procedural_world
from .scene import cast_profile, world_passage_width

__all__ = [
    "TourPlan",
    "Say",
    "seed000_office",
    "procedural_tour",
    "truth_relation",
    "truth_answer",
    "run_tour",
    "grounding_bench",
    "scene_bench",
    "fit_answer_calibration",
    "dev_bench",
    "wrong_answer_breakdown",
    "fit_adjacency",
    "table1_oracle",
]


@dataclass
class Say:
    """A description said when the chair reaches route point ``at`` (index into the path
    of stops) ``fraction`` of the way: figure, relation, landmark ("robot" or a label)."""

    stop: int
    fraction: float
    figure: str
    relation: str
    landmark: str


@dataclass
class TourPlan:
    """A world, the stops (room names or (x, y)), which rooms are tagged on entry and the
    descriptions."""

    name: str
    world: object
    stops: list
    tagged: set[str]
    says: list[Say] = field(default_factory=list)
    start: Pose2D | None = None


def truth_relation(world, figure: str, relation: str, landmark: str, chair: Pose2D) -> bool:
    """Whether "F is REL L" is true in ``world`` seen from ``chair`` (crisp ground truth);
    "next to" / "across from" a room from the rooms' outlines (``sim.guide.rooms_next_to``,
    ``rooms_across``), as the simulated guide of Session runs judges them."""
    f = np.array(world.rooms[figure].centroid)
    if relation == "in":
        room = world.room_at(chair.x, chair.y)
        return room is not None and room.name == figure
    if relation in ("next_to", "across") and landmark in world.rooms:
        from ...sim.guide import rooms_across, rooms_next_to

        judge = rooms_next_to if relation == "next_to" else rooms_across
        return judge(world, figure, landmark)
    if landmark in ("robot", "me", "you"):
        ref = chair
    else:
        lc = world.rooms[landmark].centroid
        if relation == "down":
            ref = chair
        else:
            ref = Pose2D(lc[0], lc[1], math.atan2(lc[1] - chair.y, lc[0] - chair.x))
    loc = ref.inverse_transform_points(f[None])[0]
    d, b = float(np.hypot(*loc)), math.atan2(loc[1], loc[0])
    q = math.pi / 4
    if relation == "near" or relation == "next_to":
        return d <= 6.0
    if relation == "away":
        return d > 6.0
    if relation == "front":
        return abs(b) < q
    if relation == "behind":
        return abs(b) > 3 * q
    if relation == "left":
        return q <= b <= 3 * q
    if relation == "right":
        return -3 * q <= b <= -q
    if relation == "down":
        hall = world.rooms[landmark] if landmark in world.rooms else None
        if hall is None or hall.polygon is None:
            return d > 6.0
        pts = np.asarray(hall.polygon)
        ext = pts.max(0) - pts.min(0)
        ax = 0 if ext[0] >= ext[1] else 1
        return abs(f[ax] - (chair.x, chair.y)[ax]) > 6.0
    return d > 6.0


def truth_answer(
    world, figure: str, relation: str, landmark: str, chair: Pose2D, rng, wrong_rate: float
) -> str:
    """The simulated guide's answer: the truth, flipped with probability ``wrong_rate``."""
    ok = truth_relation(world, figure, relation, landmark, chair)
    if wrong_rate > 0 and rng.random() < wrong_rate:
        ok = not ok
    return "yes" if ok else "no"


def seed000_office(which: int | None = None) -> TourPlan:
    """Seed 000's three descriptions in the built-in office world; ``which`` (0-2) keeps
    only that one (Table I's rows are separate scenarios: two descriptions of the lounge in
    one tour ground one place, and the second would settle the first without a question).

    The script (sixth pass; seed 000 §VI and Figs. 3-5: the descriptions are injected into a
    tour that goes on, and the chair asks while it travels). The chair starts in the hallway
    at its west end (x 4), beside the elevator lobby, and the guide leads it east along the
    south side (lab, cubicle, kitchen, and through the kitchen's side door into the lounge,
    which is never named), across the hallway into the reading room, back west along the
    hallway to the copy room and the conference room and finally into the elevator lobby,
    where the tour goes on to the lobby's far end (the elevators) and back out into the
    hallway (Fig. 4's path continues past the lobby). Named on entry: lab, cubicle, kitchen,
    reading room, copy room, conference room.

    1. "The lounge is down the hallway": said 20% of the way to the lab (x ≈ 6, looking east
       down a 56 m hallway; Fig. 3: candidates on both sides of the hallway).
    2. "The lounge is behind you": said as the chair, coming out of the lounge, crosses the
       hallway into the reading room (the lounge's door some 4 m behind it; Fig. 5's Q1 "Is
       the lounge near me?" was answered yes, so the chair was close to it).
    3. "The elevator lobby is down the hallway": said leaving the west end of the tour's
       middle part, 10% of the way to the copy room (x ≈ 30, the lobby 26 m west, the lounge
       20 m east: Fig. 4's competing candidate down the other way).
    """
    from ...sim.world import builtin_world_path, load_world

    world = load_world(builtin_world_path("office"))
    stops = ["lab", "cubicle", "kitchen", "lounge", "reading room", (30.0, 13.25),
             "copy room", "conference room", "elevator lobby", (4.0, 2.0),
             (14.0, 13.25)]  # fmt: skip
    tagged = {"lab", "cubicle", "kitchen", "reading room", "copy room", "conference room"}
    says = [
        Say(0, 0.2, "lounge", "down", "hallway"),
        Say(4, 0.6, "lounge", "behind", "robot"),
        Say(6, 0.1, "elevator lobby", "down", "hallway"),
    ]
    if which is not None:
        says = [says[which]]
    name = "seed000_office" if which is None else f"seed000_office_{which + 1}"
    return TourPlan(name, world, stops, tagged, says)


def _chair_in_hall(world, xy) -> bool:
    r = world.room_at(float(xy[0]), float(xy[1]))
    return r is not None and r.type == "corridor"


def procedural_tour(seed: int, n_rooms: int = 8, n_described: int = 3) -> TourPlan:
    """A tour of procedural floor ``seed``: ``n_rooms`` rooms visited in a random order
    (roughly along the hallway and back), ``n_described`` of them described from afar with a
    relation true at that moment, the others tagged."""
    world = procedural_world(seed)
    rng = np.random.default_rng(seed + 7919)
    rooms = [r for r in world.rooms.values() if r.type != "corridor"]
    pick = [rooms[i] for i in rng.choice(len(rooms), size=min(n_rooms, len(rooms)), replace=False)]
    pick.sort(key=lambda r: r.centroid[0] + rng.normal(0, 6))
    if rng.random() < 0.5:  # out along one side, back along the other
        pick = [r for r in pick if r.centroid[1] < world.start.y] + [
            r for r in reversed(pick) if r.centroid[1] >= world.start.y
        ]
    names = [r.name for r in pick]
    described = set(rng.choice(names[1:], size=min(n_described, len(names) - 1), replace=False))
    plan = TourPlan(
        f"procedural_{seed}", world, list(names), {n for n in names if n not in described}
    )
    return plan


def _path(world, start: Pose2D, stops) -> tuple[np.ndarray, list[int]]:
    """Dense path (0.25 m steps, K×2) and the index where each stop's leg begins."""
    pts = [np.array([start.x, start.y])]
    begins = []
    cur = (start.x, start.y)
    for s in stops:
        goal = world.rooms[s].goal if isinstance(s, str) else (float(s[0]), float(s[1]))
        leg = world.plan(cur, goal, clearance=0.4)
        begins.append(len(pts) - 1)
        for a, b in zip(leg[:-1], leg[1:], strict=True):
            n = max(1, int(np.hypot(*(b - a)) / 0.25))
            for t in np.linspace(0, 1, n + 1)[1:]:
                pts.append(a + t * (b - a))
        cur = goal
    return np.array(pts), begins


def _auto_says(plan: TourPlan, path: np.ndarray, begins: list[int], rng) -> list[Say]:
    """Descriptions of the untagged rooms, each said at a path point where it is distant
    (> 8 m) and a relation holds: "down the hallway" from the hallway when true, else the
    direction that holds, else "away"."""
    world = plan.world
    says = []
    for s in plan.stops:
        if not isinstance(s, str) or s in plan.tagged:
            continue
        f = np.array(world.rooms[s].centroid)
        options = []
        for k in range(0, len(path) - 1, 4):
            d = float(np.hypot(*(path[k] - f)))
            if d < 8.0 or d > 30.0:
                continue
            options.append(k)
        if not options:
            continue
        k = int(options[int(rng.integers(len(options)))])
        nxt = path[min(k + 1, len(path) - 1)]
        chair = Pose2D(path[k][0], path[k][1], math.atan2(*(nxt - path[k])[::-1]))
        if _chair_in_hall(world, path[k]) and truth_relation(world, s, "down", "hallway", chair):
            rel, lm = "down", "hallway"
        else:
            rel, lm = "away", "robot"
            for r in ("behind", "front", "left", "right"):
                if truth_relation(world, s, r, "robot", chair):
                    rel = r
                    break
        stop = max(i for i, b in enumerate(begins) if b <= k)
        end = begins[stop + 1] if stop + 1 < len(begins) else len(path)
        frac = (k - begins[stop]) / max(1, end - begins[stop])
        says.append(Say(stop, frac, s, rel, lm))
    return says


@dataclass
class TourResult:
    """Per description: figure, entropies (nats) and top-1 without/with questions, questions
    asked, and the entropies and support (regions with mass ≥ ``SUPPORT_MASS``) of seed
    000's γ_f (``H_eq3_*``, ``support_eq3_*``: Eqs. 2, 3, 9 without the plug-in's
    compatibility factor and joint); label accuracies; timings (s)."""

    name: str
    rows: list[dict] = field(default_factory=list)
    label_acc: dict[str, float] = field(default_factory=dict)
    graph_times: list[float] = field(default_factory=list)
    select_times: list[float] = field(default_factory=list)


def run_tour(plan: TourPlan, config: dict, seed: int, wrong_rate: float = 0.0) -> TourResult:
    """Drive ``plan`` and score it; see the module docstring."""
    grounding, questions, fig_of, _log = drive_tour(plan, config, seed, wrong_rate)
    return _score(plan, grounding, questions, fig_of)


def drive_tour(
    plan: TourPlan, config: dict, seed: int, wrong_rate: float = 0.0, observer=None, on_start=None
):
    """Drive ``plan``: (grounding plug-in, question plug-in, description id -> figure, log of
    (time, question, answer) per question asked). ``observer(grounding, pose, time)``, if
    given, is called at every question-selection step (``fit_answer_calibration``);
    ``on_start(grounding, questions)`` once the plug-ins exist (``table1_oracle``)."""
    from ..questions.plugin import QuestionsPlugin

    world = plan.world
    start = plan.start or world.start
    path, begins = _path(world, start, plan.stops)
    rng = np.random.default_rng(seed)
    says = plan.says or _auto_says(plan, path, begins, np.random.default_rng(seed + 1))
    grounding = GroundingPlugin(config)
    grounding.rng = rng
    questions = QuestionsPlugin(config, grounding=grounding)
    if on_start is not None:
        on_start(grounding, questions)
    answer_rng = np.random.default_rng(seed + 2)
    said_at = {}
    for s in says:
        end = begins[s.stop + 1] if s.stop + 1 < len(begins) else len(path)
        said_at.setdefault(int(begins[s.stop] + s.fraction * (end - begins[s.stop])), []).append(s)
    tagged_done: set[str] = set()
    fig_of: dict[int, str] = {}
    log: list = []
    t = 0.0
    for k in range(len(path)):
        xy = path[k]
        nxt = (
            path[min(k + 1, len(path) - 1)]
            if k + 1 < len(path)
            else path[k] + (path[k] - path[k - 1])
        )
        pose = Pose2D(float(xy[0]), float(xy[1]), math.atan2(nxt[1] - xy[1], nxt[0] - xy[0]))
        t += 0.25
        added = False
        if world.clearance_at(pose.x, pose.y) < 1.0:  # near a wall: maybe a doorway
            width = world_passage_width(world, pose.x, pose.y, pose.theta)
            grounding.observe_width(width, pose.x, pose.y, pose.theta)
        g = grounding.graph
        if (
            g is None
            or g._last_xy is None
            or math.hypot(xy[0] - g._last_xy[0], xy[1] - g._last_xy[1]) >= 1.0
        ):
            added = grounding.observe_profile(t, pose, cast_profile(world, pose.x, pose.y))
        room = world.room_at(pose.x, pose.y)
        if added and room is not None and grounding.graph is not None:
            label = room.name if room.type != "corridor" else "hallway"
            if (label in plan.tagged or label == "hallway") and label not in tagged_done:
                # the guide names the room once the chair is in it: two nodes inside
                last = grounding.graph._xy[-2:]
                inside = len(last) == 2 and all(world.room_at(*xy) is room for xy in last)
                if inside:
                    tagged_done.add(label)
                    grounding.add_tag(label)
        for s in said_at.get(k, []):
            did = grounding.describe(SpatialDescription(s.figure, s.relation, s.landmark, t, pose))
            fig_of[did] = s.figure
        if k % 4 == 0 and grounding.graph is not None:
            if observer is not None:
                observer(grounding, pose, t)
            q = questions.select(t, pose)
            if q is not None:
                ans = truth_answer(
                    world, q.figure, q.relation, q.landmark, pose, answer_rng, wrong_rate
                )
                questions.answer(q, ans, t)
                log.append((t, q, ans))
                t += 4.0  # the chair waits for the answer (stay-in-place)
    return grounding, questions, fig_of, log


def _truth_rooms(world, graph, regions) -> list[str]:
    out = []
    for pts in regions.points:
        names = []
        for x, y in pts:
            r = world.room_at(float(x), float(y))
            names.append("" if r is None else ("hallway" if r.type == "corridor" else r.name))
        out.append(Counter(names).most_common(1)[0][0])
    return out


def _score(plan: TourPlan, grounding: GroundingPlugin, questions, fig_of) -> TourResult:
    res = TourResult(plan.name)
    world = plan.world
    graph = grounding.graph
    res.graph_times = list(grounding.timings)
    res.select_times = list(questions.timings)
    if graph is None:
        return res
    best = graph.best()
    saved = {d.id: list(d.answers) for d in grounding.descriptions.values()}
    settings = {}
    for mode in ("q", "noq"):
        for d in grounding.descriptions.values():
            d.answers = saved[d.id] if mode == "q" else []
        regions, dists = grounding.particle_groundings(best)
        truth = _truth_rooms(world, graph, regions)
        settings[mode] = (regions, dists, truth, grounding.region_labels())
    for d in grounding.descriptions.values():
        d.answers = saved[d.id]
    for did, fig in fig_of.items():
        row = {"tour": plan.name, "figure": fig, "description": grounding.descriptions[did].sdc.relation,
               "questions": grounding.descriptions[did].asked}  # fmt: skip
        for mode in ("noq", "q"):
            regions, dists, truth, _ = settings[mode]
            p = dists.get(did)
            if p is None:
                row[f"H_{mode}"], row[f"top1_{mode}"] = float("nan"), 0.0
                continue
            row[f"H_{mode}"] = entropy(p)
            row[f"top1_{mode}"] = float(truth[int(np.argmax(p))] == fig)
        # seed 000's γ_f (Eqs. 2, 3, 9: relation model and answers only), whose entropy its
        # Table I reports; the regions do not depend on the answers
        regions = settings["q"][0]
        for mode in ("noq", "q"):
            p = grounding.relation_distribution(regions, did, with_answers=mode == "q")
            row[f"H_eq3_{mode}"] = float("nan") if p is None else entropy(p)
            row[f"support_eq3_{mode}"] = (
                float("nan") if p is None else float(np.sum(p >= SUPPORT_MASS))
            )
        res.rows.append(row)
    named = set(plan.tagged) | set(fig_of.values()) | {"hallway"}
    for mode, key in (("q", "questions"), ("noq", "language")):
        regions, _, truth, labels = settings[mode]
        idx = [k for k in range(len(regions)) if truth[k] in named]
        ok = [labels[int(regions.ids[k])] == truth[k] for k in idx]
        res.label_acc[key] = float(np.mean(ok)) if ok else float("nan")
    regions, _, truth, _ = settings["q"]
    idx = [k for k in range(len(regions)) if truth[k] in named]
    none_labels = [
        "hallway" if regions.type_prob("corridor")[k] > 0.5 else "" for k in range(len(regions))
    ]
    res.label_acc["none"] = (
        float(np.mean([none_labels[k] == truth[k] for k in idx])) if idx else float("nan")
    )
    return res


def _summary(results: list[TourResult], prefix: str = "") -> dict[str, float]:
    rows = [r for res in results for r in res.rows]
    out: dict[str, float] = {}
    if not rows:
        return out
    out[f"{prefix}descriptions"] = float(len(rows))
    out[f"{prefix}ground_top1_q"] = float(np.mean([r["top1_q"] for r in rows]))
    out[f"{prefix}ground_top1_noq"] = float(np.mean([r["top1_noq"] for r in rows]))
    out[f"{prefix}questions_per_description"] = float(np.mean([r["questions"] for r in rows]))
    out[f"{prefix}entropy_noq"] = float(np.nanmean([r["H_noq"] for r in rows]))
    out[f"{prefix}entropy_q"] = float(np.nanmean([r["H_q"] for r in rows]))
    out[f"{prefix}entropy_eq3_noq"] = float(np.nanmean([r["H_eq3_noq"] for r in rows]))
    out[f"{prefix}entropy_eq3_q"] = float(np.nanmean([r["H_eq3_q"] for r in rows]))
    for key in ("none", "language", "questions"):
        vals = [res.label_acc.get(key, float("nan")) for res in results]
        out[f"{prefix}label_acc_{key}"] = float(np.nanmean(vals))
    return out


def _timing(results: list[TourResult]) -> dict[str, float]:
    g = np.array([t for r in results for t in r.graph_times]) * 1000
    s = np.array([t for r in results for t in r.select_times]) * 1000
    out = {}
    if len(g):
        out["graph_update_ms_median"] = float(np.median(g))
        out["graph_update_ms_p99"] = float(np.percentile(g, 99))
    if len(s):
        out["question_select_ms_median"] = float(np.median(s))
        out["question_select_ms_p99"] = float(np.percentile(s, 99))
    return out


def grounding_bench(
    quick: bool = False, config: dict | None = None, verbose: bool = False
) -> dict[str, float]:
    """The issue-9 figures (``tourguide bench`` STANDALONE entry "grounding").

    Seed 000's three descriptions in the office, one tour each (entropies per description), then
    procedural tours (30; 6 with ``quick``) with truthful answers and with 10% wrong ones.
    """
    from ...config import default_config

    cfg = config or default_config()
    out: dict[str, float] = {}
    t0 = _time.perf_counter()
    offices = [run_tour(seed000_office(i), cfg, seed=0) for i in range(3)]
    for i, office in enumerate(offices):
        r = office.rows[0]
        out[f"seed000_{i + 1}_entropy_noq"] = r["H_noq"]
        out[f"seed000_{i + 1}_entropy_q"] = r["H_q"]
        out[f"seed000_{i + 1}_entropy_eq3_noq"] = r["H_eq3_noq"]
        out[f"seed000_{i + 1}_entropy_eq3_q"] = r["H_eq3_q"]
        out[f"seed000_{i + 1}_questions"] = float(r["questions"])
        out[f"seed000_{i + 1}_top1_q"] = r["top1_q"]
        if verbose:
            print(r)
    n = 6 if quick else 30
    truthful, noisy = [], []
    for s in range(n):
        plan = procedural_tour(100 + s)
        truthful.append(run_tour(plan, cfg, seed=s))
        noisy.append(run_tour(plan, cfg, seed=s, wrong_rate=0.1))
        if verbose:
            for r in truthful[-1].rows:
                print(r)
            print(truthful[-1].label_acc)
    out.update(_summary(truthful))
    out.update(_summary(noisy, prefix="noisy10_"))
    out.update(_timing(offices + truthful))
    out["tours"] = float(n)
    out["wall_s"] = _time.perf_counter() - t0
    return out


def scene_bench(quick: bool = False) -> dict[str, float]:
    """Accuracy of the laser scene classifier on held-out procedural floors (seeds 500+)."""
    from .scene import default_classifier, sample_training_data

    clf = default_classifier()
    rng = np.random.default_rng(500)
    worlds = [procedural_world(500 + i) for i in range(3 if quick else 10)]
    prof, types = sample_training_data(worlds, 8, rng)
    out = {"scene_accuracy": clf.accuracy(prof, types), "scene_samples": float(len(types))}
    for t in ("corridor", "room", "open"):
        m = types == t
        if m.any():
            pred = np.array(["corridor", "room", "open"])[np.argmax(clf.predict_proba(prof[m]), 1)]
            out[f"scene_recall_{t}"] = float(np.mean(pred == t))
    return out


def fit_relations(seeds=range(300, 306), params=None) -> dict[str, float]:
    """Re-fit the relation models' thresholds on labelled examples from *training* floors
    (procedural seeds 300+, disjoint from the benchmark's 100-129): chair poses every 2 m
    along each tour's path, every room centroid as a figure, labelled by the simulated
    guide's judgement (``truth_relation``). Fits ``down_min`` ("down the hallway", with the
    hallway's true axis) and ``near_distance`` (near); the soft edge widths stay as designed
    (region centroids are means of the chair's nodes, not the rooms' centroids, so a crisp
    fit to true centroids would be over-confident). Returns the fitted values and the
    number of examples; the defaults in ``[grounding]`` were set from this
    (docs/grounding.md gives the command)."""
    from .relations import Axis, RelationParams, fit_params

    base = params or RelationParams()
    down: list = []
    near: list = []
    for seed in seeds:
        plan = procedural_tour(seed)
        world = plan.world
        path, _ = _path(world, world.start, plan.stops)
        hall = [r for r in world.rooms.values() if r.type == "corridor"][0]
        axis = Axis.from_points(np.asarray(hall.polygon, dtype=float))
        rooms = [r for r in world.rooms.values() if r.type != "corridor"]
        for k in range(0, len(path) - 1, 8):
            nxt = path[k + 1]
            chair = Pose2D(path[k][0], path[k][1], math.atan2(*(nxt - path[k])[::-1]))
            in_hall = _chair_in_hall(world, path[k])
            for r in rooms:
                c = np.array(r.centroid)
                if in_hall:
                    ok = truth_relation(world, r.name, "down", "hallway", chair)
                    down.append((c, chair, axis, ok))
                near.append((c, chair, None, truth_relation(world, r.name, "near", "robot", chair)))

    def fit(rows, relation, key):
        figs = np.array([r[0] for r in rows])
        refs = [r[1] for r in rows]
        truth = np.array([r[3] for r in rows])
        axes = [r[2] for r in rows]
        got = fit_params(relation, figs, refs, truth, base, key=key,
                         grid=np.arange(2.0, 9.01, 0.25), axes=axes, viewers=refs)  # fmt: skip
        return float(getattr(got, key))

    return {
        "down_min": fit(down, "down", "down_min"),
        "near_distance": fit(near, "near", "near_distance"),
        "examples_down": float(len(down)),
        "examples_near": float(len(near)),
    }


#: The questions whose answers are calibrated: the situated relations to the chair and the
#: non-situated "near" to a labelled region (the question templates, ``questions.plugin``).
CALIBRATED = tuple(f"{r}|robot" for r in ("near", "away", "front", "behind", "left", "right")) + (
    "near|region",
)


def _fit_logistic(x: np.ndarray, y: np.ndarray, c: float = 1.0) -> tuple[float, float]:
    """(slope, intercept) of p(y) = σ(slope · x + intercept): scikit-learn's L2-penalized
    logistic regression (``c`` its inverse strength; the penalty keeps the fit finite when
    every y is 0, as for "near|region"). All-one or all-zero labels get a flat fit."""
    from sklearn.linear_model import LogisticRegression

    if y.min() == y.max():
        eps = 1.0 / (len(y) + 2)
        b = math.log((1 - eps) / eps) * (1 if y[0] > 0.5 else -1)
        return 0.0, b
    m = LogisticRegression(C=c).fit(x.reshape(-1, 1), y.astype(int))
    return float(m.coef_[0, 0]), float(m.intercept_[0])


def _training_observations(seeds, cfg: dict, every: int, visit) -> None:
    """Drive the procedural tours ``seeds`` as the benchmark does and, at every ``every``-th
    question step, call ``visit(world, grounding, pose, regions, truth)`` with the best
    particle's region groundings and each region's true room name (the fits' examples)."""
    for seed in seeds:
        plan = procedural_tour(seed)
        world = plan.world
        step = [0]

        def observe(grounding, pose, t, world=world, step=step):
            step[0] += 1
            if step[0] % every:
                return
            regions, _ = grounding.particle_groundings(grounding.graph.best())
            visit(world, grounding, pose, regions, _truth_rooms(world, grounding.graph, regions))

        drive_tour(plan, cfg, seed=seed % 100, observer=observe)


def fit_answer_calibration(
    seeds=range(300, 306), config: dict | None = None, every: int = 3
) -> dict[str, tuple[float, float, float]]:
    """Fit ``grounding.ANSWER_CALIBRATION`` on *training* floors (procedural seeds 300+,
    disjoint from the benchmark's 100-129 and the dev floors 200-207): the tours are driven
    as in the benchmark; at every ``every``-th question step, for every region of the best
    particle whose true room is a named room (not the hallway), every calibrated question
    (``CALIBRATED``; the landmarks of "near|region": the tagged labels) gives an example
    (the relation model's r at the region, the simulated guide's crisp judgement
    ``truth_relation`` about that room). Per question kind a logistic regression on
    logit(r). Returns {key: (slope, intercept, base rate of yes)}."""
    from ...config import default_config
    from .grounding import CORRIDOR_WORDS, EGOCENTRIC, relation_to_landmark

    cfg = config or default_config()
    rows: dict[str, list[tuple[float, bool]]] = {k: [] for k in CALIBRATED}

    def visit(world, grounding, pose, regions, truth):
        labels = sorted({lab for ev in regions.labels for lab in ev if lab not in CORRIDOR_WORDS})
        for key in CALIBRATED:
            rel, kind = key.split("|")
            for lm in ["robot"] if kind == "robot" else labels:
                if lm not in EGOCENTRIC and lm not in world.rooms:
                    continue
                r, ok = relation_to_landmark(regions, rel, lm, pose, grounding.relation_params)
                if not ok:
                    continue
                for k, name in enumerate(truth):
                    if name in ("", "hallway") or name == lm:
                        continue
                    rows[key].append((float(r[k]), truth_relation(world, name, rel, lm, pose)))

    _training_observations(seeds, cfg, every, visit)
    out = {}
    for key, ex in rows.items():
        if not ex:
            continue
        r = np.clip(np.array([e[0] for e in ex]), 1e-4, 1 - 1e-4)
        y = np.array([e[1] for e in ex], dtype=float)
        out[key] = (*_fit_logistic(np.log(r / (1 - r)), y), float(y.mean()))
    return out


#: Seed 000 Table I: (description, entropy without questions, with, number of questions).
TABLE_I = (
    ("the lounge is down the hallway", 2.015, 0.620, 3),
    ("the lounge is behind you", 0.705, 0.056, 1),
    ("the elevator lobby is down the hallway", 1.320, 0.325, 1),
)


#: The regions carrying Table I's groundings in seed 000's Figs. 3-5 (the printed
#: probabilities reproduce Table I's entropies over exactly these regions; Fig. 3 prints 7
#: whose prior sums to 0.91, and an eighth of 0.09 gives 2.017 ≈ 2.015), in TABLE_I's order.
TABLE_I_SUPPORT = (8, 3, 4)

#: A region with at least this grounding mass counts in ``support_eq3_*`` (the paper's
#: figures print probabilities to two decimals; Fig. 5's smallest is 0.01).
SUPPORT_MASS = 0.01


def _config(overrides: dict[str, object] | None):
    from ...config import default_config

    cfg = default_config()
    for key, value in (overrides or {}).items():
        section, name = key.split(".", 1)
        if name not in cfg.get(section, {}):
            raise ValueError(f"unknown configuration key {key!r}")
        cfg[section][name] = value
    return cfg


def table1(overrides: dict[str, object] | None = None, seed: int = 0) -> list[dict]:
    """Seed 000 Table I's rows reproduced (``seed000_office(i)``, one office tour each, the
    benchmark's truthful guide) with configuration ``overrides`` ({"section.key": value}):
    per row the entropies (nats) without and with questions, the reduction, the paper's
    figures (``TABLE_I``) and the questions asked with their answers."""
    cfg = _config(overrides)
    out = []
    for i, (text, h0, h1, nq) in enumerate(TABLE_I):
        plan = seed000_office(i)
        grounding, questions, fig_of, log = drive_tour(plan, cfg, seed)
        r = _score(plan, grounding, questions, fig_of).rows[0]
        out.append({
            "row": i + 1, "description": text, "H_noq": r["H_noq"], "H_q": r["H_q"],
            "reduction": r["H_noq"] - r["H_q"], "H_eq3_noq": r["H_eq3_noq"],
            "H_eq3_q": r["H_eq3_q"], "reduction_eq3": r["H_eq3_noq"] - r["H_eq3_q"],
            "support_eq3_noq": r["support_eq3_noq"], "paper_support": TABLE_I_SUPPORT[i],
            "questions": r["questions"],
            "top1_q": r["top1_q"], "paper_H_noq": h0, "paper_H_q": h1,
            "paper_reduction": h0 - h1, "paper_questions": nq,
            "asked": [(round(t), q.text, a) for t, q, a in log],
        })  # fmt: skip
    return out


def table1_oracle(
    row: int, overrides: dict[str, object] | None = None, seed: int = 0, top: int = 3
) -> list[dict]:
    """Which question would have reduced Table I's entropy most (ninth pass): row ``row``
    (1-3) driven as in ``table1``; at every question step after the description, every
    candidate question the plug-in considers is scored by the reduction of seed 000's γ_f
    (``relation_distribution``, nats, best particle) that the benchmark guide's truthful
    answer to it would give, beside its QMDP value Q̄ (Eq. 7, value minus cost) and the
    cost (Eq. 6) of a question about the description then. Per step: time (s), chair
    position, γ_f's entropy, the cost, the plug-in's choice and Q̄, and the ``top``
    candidates by that reduction as (reduction, relation, landmark, truthful answer, Q̄)."""
    from ..questions.qmdp import question_cost
    from .grounding import Answer

    cfg = _config(overrides)
    plan = seed000_office(row - 1)
    made: list = []
    steps: list[dict] = []

    def observe(g, pose, t):
        if not made or not g.descriptions:
            return
        qp = made[-1]
        d = next(iter(g.descriptions.values()))
        regions, _ = g.particle_groundings(g.graph.best())
        gf = g.relation_distribution(regions, d.id)
        if gf is None:
            return
        h = entropy(gf)
        ranked = qp.candidates(t, pose)
        if not ranked:
            return
        scored = []
        for c, q in ranked:
            z = truth_answer(plan.world, d.sdc.figure, c.relation, c.landmark, pose, None, 0.0)
            d.answers.append(Answer(c.relation, c.landmark, pose, z))
            after = g.relation_distribution(regions, d.id)
            d.answers.pop()
            gain = h - (entropy(after) if after is not None else h)
            scored.append((round(gain, 3), c.relation, c.landmark, z, round(float(q), 3)))
        scored.sort(key=lambda x: -x[0])
        steps.append({
            "t": round(t, 1), "xy": (round(pose.x, 1), round(pose.y, 1)), "H_eq3": round(h, 3),
            "cost": round(question_cost(qp.params, t, qp.last_question_time, d.last_asked,
                                        d.asked), 3),
            "choice": (ranked[0][0].relation, ranked[0][0].landmark, round(ranked[0][1], 3)),
            "best": scored[:top],
        })  # fmt: skip

    drive_tour(plan, cfg, seed, observer=observe, on_start=lambda g, q: made.append(q))
    return steps


#: The tuning floors of the fifth pass: dev floors 200-207 and training floors 300-305.
DEV_SEEDS = tuple(range(200, 208)) + tuple(range(300, 306))


def dev_bench(
    overrides: dict[str, object] | None = None,
    seeds=DEV_SEEDS,
    wrong_rate: float = 0.0,
) -> dict[str, float]:
    """The figures of the dev table (docs/grounding.md, "Fifth pass"): the benchmark's
    driving and scoring on the tuning floors (never the benchmark's 100-129), with
    configuration ``overrides`` as {"section.key": value}. Tour ``s`` uses seed ``s % 100``."""
    cfg = _config(overrides)
    rows = []
    for s in seeds:
        rows += run_tour(procedural_tour(s), cfg, seed=s % 100, wrong_rate=wrong_rate).rows
    return {
        "descriptions": float(len(rows)),
        "ground_top1_q": float(np.mean([r["top1_q"] for r in rows])),
        "ground_top1_noq": float(np.mean([r["top1_noq"] for r in rows])),
        "questions_per_description": float(np.mean([r["questions"] for r in rows])),
    }


def wrong_answer_breakdown(
    seeds=range(100, 130), wrong_rate: float = 0.1, config: dict | None = None
) -> dict[str, float]:
    """Why descriptions fail with wrong answers: per failed description (top-1 with
    questions wrong, in the ``wrong_rate`` variant), whether a question about it got a wrong
    answer (``own_wrong``), only questions about other descriptions did (``other_wrong``:
    the joint "one place per region" may have carried it over), or none did
    (``no_wrong``); and how many of them were right with truthful answers. Tour ``s`` uses
    seed ``s - seeds[0]`` as in ``grounding_bench``."""
    from ...config import default_config

    cfg = config or default_config()
    seeds = list(seeds)
    out = dict.fromkeys(
        ("descriptions", "failed", "own_wrong", "other_wrong", "no_wrong", "right_truthful"), 0.0
    )
    for s in seeds:
        plan = procedural_tour(s)
        seed = s - seeds[0]
        truthful = run_tour(plan, cfg, seed=seed)
        grounding, questions, fig_of, log = drive_tour(plan, cfg, seed, wrong_rate)
        noisy = _score(plan, grounding, questions, fig_of)
        wrong: dict[int, int] = {}
        for _t, q, ans in log:
            pose = questions._poses[q.key]
            if (ans == "yes") != truth_relation(plan.world, q.figure, q.relation, q.landmark, pose):
                wrong[q.description_id] = wrong.get(q.description_id, 0) + 1
        did_of = {f: d for d, f in fig_of.items()}
        right = {r["figure"]: r["top1_q"] for r in truthful.rows}
        for r in noisy.rows:
            out["descriptions"] += 1
            if r["top1_q"]:
                continue
            out["failed"] += 1
            d = did_of[r["figure"]]
            if wrong.get(d):
                out["own_wrong"] += 1
            elif any(v for k, v in wrong.items() if k != d):
                out["other_wrong"] += 1
            else:
                out["no_wrong"] += 1
            out["right_truthful"] += float(right.get(r["figure"], 0.0))
    return out


def fit_adjacency(
    seeds=range(300, 306), config: dict | None = None, every: int = 3
) -> dict[str, float]:
    """Fit ``next_to_gap``, ``across_gap`` and ``adjacency_width`` (``relations.
    adjacency_likelihood``) on *training* floors (procedural seeds 300+, disjoint from the
    benchmark's 100-129 and the dev floors 200-207): the tours are driven as in the
    benchmark; at every ``every``-th question step, in the best particle, for every region
    tagged L (its true room L) and every other region whose true room is a named room, one
    example per relation: the model's terms (same-side probability, gap between the
    extents along the hallway axis) and the simulated guide's geometric judgement
    (``sim.guide.rooms_next_to`` / ``rooms_across``). Maximum likelihood over a grid.
    Returns the fitted values, the examples and the rates of "yes"."""
    from ...config import default_config
    from ...sim.guide import rooms_across, rooms_next_to
    from .grounding import CORRIDOR_WORDS, hallway_axis
    from .relations import sigmoid

    cfg = config or default_config()
    rows: dict[str, list[tuple[float, float, bool]]] = {"next_to": [], "across": []}

    def visit(world, grounding, pose, regions, truth):
        axis = hallway_axis(regions)
        if axis is None:
            return
        u = np.asarray(axis.direction)
        nrm = np.array([-u[1], u[0]])
        o = np.asarray(axis.origin)
        ext = []
        for pts in regions.points:
            q = np.asarray(pts, dtype=float).reshape(-1, 2) - o
            s = q @ u
            ext.append((s.min(), s.max(), float(np.mean(q @ nrm))))
        for j, ev in enumerate(regions.labels):
            lm = next((lab for lab in ev if lab not in CORRIDOR_WORDS), None)
            if lm is None or truth[j] != lm:
                continue
            for k, name in enumerate(truth):
                if k == j or name in ("", "hallway", lm):
                    continue
                gap = max(ext[k][0] - ext[j][1], ext[j][0] - ext[k][1])
                pf, pl = float(sigmoid(ext[k][2])), float(sigmoid(ext[j][2]))
                same = pf * pl + (1 - pf) * (1 - pl)
                rows["next_to"].append((same, gap, rooms_next_to(world, name, lm)))
                rows["across"].append((1 - same, gap, rooms_across(world, name, lm)))

    _training_observations(seeds, cfg, every, visit)
    out: dict[str, float] = {}
    widths = (0.5, 0.75, 1.0, 1.5, 2.0)
    for rel, key in (("next_to", "next_to_gap"), ("across", "across_gap")):
        ex = np.array([(a, b, c) for a, b, c in rows[rel]], dtype=float)
        if len(ex) == 0:
            continue
        side, gap, y = ex[:, 0], ex[:, 1], ex[:, 2] > 0.5
        best = (-np.inf, 0.0, 1.0)
        for thr in np.arange(-6.0, 16.01, 0.25):
            for w in widths:
                pr = np.clip(side * sigmoid((thr - gap) / w), 1e-6, 1 - 1e-6)
                ll = float(np.sum(np.where(y, np.log(pr), np.log1p(-pr))))
                if ll > best[0]:
                    best = (ll, float(thr), float(w))
        out[key] = best[1]
        out[f"{rel}_width"] = best[2]
        out[f"{rel}_examples"] = float(len(y))
        out[f"{rel}_yes_rate"] = float(y.mean())
    return out
