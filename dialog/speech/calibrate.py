"""Calibrate the recognizer's rejection thresholds on half of the speech corpus.

``python -m tourguide.dialog.speech.calibrate [--quick] [--max-false-accept 0.03]
[--streaming on|off] [--set KEY=VALUE ...] [--trials FILE] [--json FILE]``
(``--word-margin-only --trials FILE [--wrong-cost 2]``: :func:`fit_word_margin`;
``--slot-margin-only --trials FILE [--wrong-cost 2]``: :func:`fit_slot_margin`)

1. runs the speech benchmark (:func:`tourguide.dialog.speech.bench.run_asr_bench`) with the
   rejection tests switched off (``reject_below = 0``, ``max_unmatched_s`` = 99 s), so every
   in-grammar hypothesis is kept together with the features the tests use (``margin``,
   ``word_s``, ``filler_s``, ``outside_s``, ``nbest_posterior``, ``word_margin_content_min``);
   ``--trials FILE`` reads the
   trials of such a run (its ``--json`` output) instead of running it again;
2. splits the corpus by sentence: even indices of ``IN_GRAMMAR``/``OUT_OF_GRAMMAR`` are the
   calibration half, odd indices the held-out half (each sentence is in one half only, under
   every noise condition and mode);
3. grid-searches ``margin_mid``, ``margin_mid_per_s``, ``margin_mid_short_per_s``,
   ``max_unmatched_s`` and ``min_word_margin`` (the worst content word's margin; ``--no-word-check``: off) (with
   ``margin_scale`` and ``reject_below`` as configured) for the best mean intent+slots
   accuracy over the three conditions on the calibration half, subject to at most
   ``--max-false-accept`` out-of-grammar acceptances (clean and white noise) on that half;
4. prints the figures of the chosen thresholds on both halves. The held-out half's are the
   honest ones; the thresholds are applied exactly as
   :meth:`~tourguide.dialog.speech.asr.PocketsphinxRecognizer.finish` applies them.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from .asr import margin_midpoint

__all__ = [
    "split_half",
    "apply_thresholds",
    "calibrate",
    "calibrate_regimes",
    "word_margin_figures",
    "fit_word_margin",
    "slot_factor",
    "slot_margin_figures",
    "fit_slot_margin",
    "main",
]

NO_REJECTION: tuple[tuple[str, Any], ...] = (
    ("reject_below", 0.0),
    ("max_unmatched_s", 99.0),
    ("noisy_max_unmatched_s", 99.0),
    ("min_word_margin", -99.0),
)


def split_half(trial: dict[str, Any]) -> str:
    """ "cal" for even sentence indices of the corpus, "test" for odd ones."""
    from .corpus import IN_GRAMMAR, OUT_OF_GRAMMAR

    if trial["kind"] == "ig":
        index = [t for _, t in IN_GRAMMAR].index(trial["ref"])
    else:
        index = list(OUT_OF_GRAMMAR).index(trial["ref"])
    return "cal" if index % 2 == 0 else "test"


def apply_thresholds(
    trials: list[dict[str, Any]],
    margin_mid: float,
    margin_mid_per_s: float,
    max_unmatched_s: float,
    margin_scale: float = 0.25,
    reject_below: float = 0.3,
    min_word_margin: float = -99.0,
    margin_feature: str = "utterance",
    margin_mid_short_per_s: float = 0.0,
) -> dict[str, float]:
    """The bench's summary figures had these thresholds been in force: per condition the
    exact and intent+slots accuracy of in-grammar trials, and the out-of-grammar acceptance.
    ``trials`` come from a run without rejection (``NO_REJECTION``)."""
    groups: dict[tuple[str, str], list[tuple[bool, bool, bool]]] = {}
    for t in trials:
        ok = bool(t["accepted"])
        if ok:
            mid = margin_midpoint(t["word_s"], margin_mid, margin_mid_per_s, margin_mid_short_per_s)
            m = t["margin"]
            if margin_feature == "span" and t.get("span_margin", 99.0) < 90.0:
                m = t["span_margin"]
            z = max(-60.0, min(60.0, -(m - mid) / margin_scale))
            conf = t["nbest_posterior"] / (1.0 + math.exp(z))
            ok = conf >= reject_below and t["filler_s"] + t["outside_s"] <= max_unmatched_s
            ok = ok and t.get("word_margin_content_min", 99.0) >= min_word_margin
        groups.setdefault((t["kind"], t["cond"]), []).append(
            (ok, ok and bool(t["semantic"]), ok and bool(t["exact"]))
        )
    out: dict[str, float] = {}
    for (kind, cond), rows in sorted(groups.items()):
        a = np.array(rows, dtype=float)
        if kind == "ig":
            out[f"{cond}_exact"] = float(a[:, 2].mean())
            out[f"{cond}_semantic"] = float(a[:, 1].mean())
        else:
            out[f"oog_{cond}"] = float(a[:, 0].mean())
    return out


def _objective(r: dict[str, float]) -> float:
    keys = [k for k in r if k.endswith("_semantic")]
    return float(np.mean([r[k] for k in keys])) if keys else 0.0


def calibrate(
    trials: list[dict[str, Any]],
    max_false_accept: float = 0.03,
    word_check: bool = True,
    **fixed: Any,
) -> dict[str, Any]:
    """Grid search on the calibration half (see the module docstring); returns the chosen
    thresholds and the figures on each half."""
    cal = [t for t in trials if split_half(t) == "cal"]
    test = [t for t in trials if split_half(t) == "test"]
    best: tuple[float, ...] | None = None
    measured = any(t.get("word_margin_content_min", 99.0) < 90.0 for t in trials)
    word_grid = [-99.0]
    if word_check and measured:
        word_grid += [float(v) for v in np.round(np.arange(-4.0, 1.01, 0.25), 2)]
    short_grid = [0.0] + [float(v) for v in np.round(np.arange(0.5, 4.01, 0.5), 2)]
    for wm in word_grid:
        for mid in np.round(np.arange(-1.6, 1.21, 0.1), 2):
            for per_s in np.round(np.arange(0.0, 1.21, 0.1), 2):
                for unmatched in (0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 99.0):
                    for short in short_grid:
                        r = apply_thresholds(
                            cal,
                            mid,
                            per_s,
                            unmatched,
                            min_word_margin=float(wm),
                            margin_mid_short_per_s=short,
                            **fixed,
                        )
                        fa = max(v for k, v in r.items() if k.startswith("oog_"))
                        if fa > max_false_accept:
                            continue
                        s = _objective(r)
                        # (ties keep the first: the smaller short-command slope)
                        if best is None or s > best[0] + 1e-9:
                            best = (s, float(mid), float(per_s), float(unmatched), float(wm), short)
    if best is None:
        raise ValueError(f"no thresholds keep false accepts <= {max_false_accept}")
    _, mid, per_s, unmatched, wm, short = best
    chosen = {
        "margin_mid": mid,
        "margin_mid_per_s": per_s,
        "max_unmatched_s": unmatched,
        "min_word_margin": wm,
        "margin_mid_short_per_s": short,
    }
    kw = {"min_word_margin": wm, "margin_mid_short_per_s": short, **fixed}
    return {
        "thresholds": chosen,
        "calibration_half": apply_thresholds(cal, mid, per_s, unmatched, **kw),
        "held_out_half": apply_thresholds(test, mid, per_s, unmatched, **kw),
        "no_rejection_all": apply_thresholds(trials, -1e9, 0.0, 1e9, reject_below=0.0),
    }


def _kept_figures(trials: list[dict[str, Any]], keep: Any) -> dict[str, float]:
    """The summary figures had only the trials for which ``keep(trial)`` is true stayed
    accepted (on top of their own ``accepted``). Per condition: ``<cond>_semantic``
    (intent+slots right), ``<cond>_wrong`` (a wrong intent or slot accepted, a count) and
    ``oog_<cond>`` (out-of-grammar acceptance)."""
    out: dict[str, float] = {}
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for t in trials:
        groups.setdefault((t["kind"], t["cond"]), []).append(t)
    for (kind, cond), rows in sorted(groups.items()):
        kept = [bool(t["accepted"]) and bool(keep(t)) for t in rows]
        if kind == "ig":
            out[f"{cond}_semantic"] = float(
                np.mean([k and bool(t["semantic"]) for k, t in zip(kept, rows, strict=True)])
            )
            out[f"{cond}_wrong"] = float(
                sum(k and not t["semantic"] for k, t in zip(kept, rows, strict=True))
            )
        else:
            out[f"oog_{cond}"] = float(np.mean(kept))
    return out


def word_margin_figures(trials: list[dict[str, Any]], min_word_margin: float) -> dict[str, float]:
    """The summary figures had ``min_word_margin`` been in force on top of the rejection the
    trials were run with (their own ``accepted``; the run must have had ``word_check`` on,
    so ``word_margin_content_min`` was recorded; 99 = not measured, never rejected). The
    per-word test rejects after the confidence tests and triggers no rescue, so this is
    exactly the recognizer's decision. Figures as :func:`_kept_figures`."""
    return _kept_figures(
        trials, lambda t: t.get("word_margin_content_min", 99.0) >= min_word_margin
    )


def slot_factor(slot_margin: float, slot_margin_mid: float, margin_scale: float) -> float:
    """The factor the slot check multiplies the best hypothesis's confidence by (as
    :meth:`~tourguide.dialog.speech.asr.PocketsphinxRecognizer._check_slots`): the logistic
    of ``(slot_margin - slot_margin_mid) / margin_scale``; 1 when the best path has no slot
    (``slot_margin`` 99) or the check is off (``slot_margin_mid`` -99)."""
    if slot_margin >= 98.0 or slot_margin_mid <= -99.0:
        return 1.0
    z = max(-60.0, min(60.0, -(slot_margin - slot_margin_mid) / margin_scale))
    return 1.0 / (1.0 + math.exp(z))


def slot_margin_figures(
    trials: list[dict[str, Any]],
    slot_margin_mid: float,
    margin_scale: float = 0.25,
    reject_below: float = 0.3,
) -> dict[str, float]:
    """The summary figures had ``slot_margin_mid`` been in force on top of the decisions the
    trials were run with (``slot_check`` on, ``slot_margin_mid`` -99: the ``slot_margin``
    recorded, every ``confidence`` unscaled). The factor applies last, after the rescues, so
    an accepted trial stays accepted when ``confidence x factor >= reject_below``: exactly
    the recognizer's decision. Figures as :func:`_kept_figures`; also ``<cond>_asked``: right
    lines whose scaled confidence falls below the dialog's 0.5 (asked back, a count)."""

    def conf(t: dict[str, Any]) -> float:
        f = slot_factor(float(t.get("slot_margin", 99.0)), slot_margin_mid, margin_scale)
        return float(t.get("confidence", 0.0)) * f

    out = _kept_figures(trials, lambda t: conf(t) >= reject_below)
    for t in trials:
        if t["kind"] == "ig":
            key = f"{t['cond']}_asked"
            out.setdefault(key, 0.0)
            if t["accepted"] and t["semantic"] and reject_below <= conf(t) < 0.5:
                out[key] += 1.0
    return out


def _fit_1d(
    trials: list[dict[str, Any]],
    figures: Any,
    grid: tuple[float, ...],
    off: float,
    max_false_accept: float,
    wrong_cost: float,
) -> float:
    """The value of ``grid`` (or ``off``) whose ``figures(cal_trials, value)`` on the
    calibration half have the best mean intent+slots accuracy over the conditions minus
    ``wrong_cost`` x the wrong accepts (as a fraction of one condition's in-grammar trials,
    summed over the conditions and divided by their number), among those with at most
    ``max_false_accept`` out-of-grammar acceptance in every condition (when none has, the
    lowest acceptance); ties keep the earlier value (``off`` first, then ``grid`` in
    order)."""
    cal = [t for t in trials if split_half(t) == "cal"]

    def key(v: float) -> tuple[float, float]:
        r = figures(cal, v)
        acc = [x for k, x in r.items() if k.endswith("_semantic")]
        n = max(1, sum(1 for t in cal if t["kind"] == "ig") // max(1, len(acc)))
        wrong = sum(x for k, x in r.items() if k.endswith("_wrong")) / n
        fa = max((x for k, x in r.items() if k.startswith("oog_")), default=0.0)
        ok = fa <= max_false_accept + 1e-12
        score = float(np.mean(acc)) - wrong_cost * wrong / max(1, len(acc)) if acc else 0.0
        return (1.0 if ok else -fa, score)

    best, best_key = off, key(off)
    for v in grid:
        k = key(v)
        if k > (best_key[0], best_key[1] + 1e-9):
            best, best_key = float(v), k
    return best


def fit_slot_margin(
    trials: list[dict[str, Any]],
    max_false_accept: float = 0.05,
    wrong_cost: float = 2.0,
    margin_scale: float = 0.25,
    reject_below: float = 0.3,
    grid: tuple[float, ...] = tuple(float(v) for v in np.round(np.arange(-1.5, 1.55, 0.05), 2)),
) -> dict[str, Any]:
    """Fit ``slot_margin_mid`` alone on the calibration half of a run made with the other
    thresholds in force and ``slot_check`` on (recorded only), with the objective of
    :func:`_fit_1d` (a wrong accept costs ``wrong_cost`` rejections; the lowest midpoint
    wins ties, -99 = off first). Returns the chosen value and the figures of both halves and
    of all trials, and those without the check (``off_all``)."""

    def figures(rows: list[dict[str, Any]], mid: float) -> dict[str, float]:
        return slot_margin_figures(rows, mid, margin_scale, reject_below)

    best = _fit_1d(trials, figures, grid, -99.0, max_false_accept, wrong_cost)
    return {
        "slot_margin_mid": best,
        "calibration_half": figures([t for t in trials if split_half(t) == "cal"], best),
        "held_out_half": figures([t for t in trials if split_half(t) == "test"], best),
        "all": figures(trials, best),
        "off_all": figures(trials, -99.0),
    }


def fit_word_margin(
    trials: list[dict[str, Any]],
    max_false_accept: float = 0.05,
    wrong_cost: float = 2.0,
    grid: tuple[float, ...] = tuple(float(v) for v in np.round(np.arange(-3.0, -0.45, 0.1), 2)),
) -> dict[str, Any]:
    """Fit ``min_word_margin`` alone on the calibration half of a run made with the other
    thresholds in force and ``word_check`` on (``min_word_margin`` off): the value of
    ``grid`` (or -99, off) with the best mean intent+slots accuracy over the conditions
    minus ``wrong_cost`` x the wrong accepts (as a fraction of the in-grammar trials of one
    condition, summed over the conditions, divided by their number: a wrong label costs
    ``wrong_cost`` times what a rejection, which only asks again, costs), among those with
    at most ``max_false_accept`` out-of-grammar acceptance in every condition (when none
    has, the lowest acceptance); ties keep the lower threshold. Returns the chosen value and
    the figures of both halves and of all trials."""
    cal = [t for t in trials if split_half(t) == "cal"]
    best = _fit_1d(trials, word_margin_figures, grid, -99.0, max_false_accept, wrong_cost)
    return {
        "min_word_margin": best,
        "calibration_half": word_margin_figures(cal, best),
        "held_out_half": word_margin_figures([t for t in trials if split_half(t) == "test"], best),
        "all": word_margin_figures(trials, best),
        "off_all": word_margin_figures(trials, -99.0),
    }


def _regime(t: dict[str, Any], below_db: float) -> str:
    """ "noisy" when the recognizer's SNR estimate of the trial (``utt_snr_db``, recorded by
    the bench) is below ``below_db``; trials without one (older runs) go by their
    condition."""
    snr = t.get("utt_snr_db")
    if snr is None or snr < 0:
        return "clean" if t["cond"] == "clean" else "noisy"
    return "noisy" if snr < below_db else "clean"


def calibrate_regimes(
    trials: list[dict[str, Any]],
    max_false_accept: float = 0.03,
    below_grid: tuple[float, ...] = (12.0, 13.0, 14.0, 15.0, 16.5),
    **fixed: Any,
) -> dict[str, Any]:
    """Two regimes (``speech.noisy_below_db``): for each gate of ``below_grid`` the trials
    are split by the recognizer's own SNR estimate of each (:func:`_regime`) and each part's
    thresholds (``margin_mid*``/``max_unmatched_s``; ``noisy_*``) are fitted with
    :func:`calibrate` on its calibration half (out-of-grammar acceptance at most
    ``max_false_accept`` within each part, so within each condition too); the gate with the
    best mean intent+slots accuracy over the three conditions on the calibration half wins.
    Figures are per condition over both parts."""
    best: tuple[float, dict[str, Any]] | None = None
    for below in below_grid:
        parts = {r: [t for t in trials if _regime(t, below) == r] for r in ("clean", "noisy")}
        try:
            fits = {r: calibrate(p, max_false_accept, False, **fixed) for r, p in parts.items()}
        except ValueError:
            continue
        thresholds = {"noisy_below_db": below, **fits["clean"]["thresholds"]}
        thresholds.update({f"noisy_{k}": v for k, v in fits["noisy"]["thresholds"].items()})
        thresholds.pop("noisy_min_word_margin", None)
        halves = {}
        for half in ("cal", "test"):
            rows = []
            for r, p in parts.items():
                th = fits[r]["thresholds"]
                rows += [(t, r, th) for t in p if split_half(t) == half]
            halves[half] = _apply_parts(rows, **fixed)
        score = _objective(halves["cal"])
        if best is None or score > best[0] + 1e-9:
            best = (
                score,
                {
                    "thresholds": thresholds,
                    "calibration_half": halves["cal"],
                    "held_out_half": halves["test"],
                    "no_rejection_all": apply_thresholds(trials, -1e9, 0.0, 1e9, reject_below=0.0),
                },
            )
    if best is None:
        raise ValueError(f"no thresholds keep false accepts <= {max_false_accept}")
    return best[1]


def _apply_parts(rows: list[tuple[dict[str, Any], str, dict[str, float]]], **fixed: Any):
    """Per-condition figures of trials each judged with its own regime's thresholds."""
    groups: dict[tuple[str, str], list[tuple[bool, bool]]] = {}
    for t, _r, th in rows:
        one = apply_thresholds(
            [t],
            th["margin_mid"],
            th["margin_mid_per_s"],
            th["max_unmatched_s"],
            min_word_margin=th["min_word_margin"],
            margin_mid_short_per_s=th["margin_mid_short_per_s"],
            **fixed,
        )
        key = (t["kind"], t["cond"])
        if t["kind"] == "ig":
            groups.setdefault(key, []).append(
                (one[f"{t['cond']}_semantic"] > 0, one[f"{t['cond']}_exact"] > 0)
            )
        else:
            groups.setdefault(key, []).append((one[f"oog_{t['cond']}"] > 0, False))
    out: dict[str, float] = {}
    for (kind, cond), vals in sorted(groups.items()):
        a = np.array(vals, dtype=float)
        if kind == "ig":
            out[f"{cond}_semantic"], out[f"{cond}_exact"] = (
                float(a[:, 0].mean()),
                float(a[:, 1].mean()),
            )
        else:
            out[f"oog_{cond}"] = float(a[:, 0].mean())
    return out


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m tourguide.dialog.speech.calibrate")
    parser.add_argument("--quick", action="store_true", help="a third of the corpus")
    parser.add_argument("--max-false-accept", type=float, default=0.03)
    parser.add_argument("--trials", metavar="FILE", help="trials of an earlier run (--json)")
    parser.add_argument("--json", metavar="FILE", help="write the run's trials here")
    parser.add_argument(
        "--streaming",
        choices=("on", "off", "config"),
        default="config",
        help="calibrate the streaming decoder (on) or the whole-segment one (off)",
    )
    parser.add_argument(
        "--set", metavar="KEY=VALUE", action="append", default=[], help="[speech] override"
    )
    parser.add_argument(
        "--margin-feature",
        choices=("span", "utterance"),
        help="the margin the thresholds act on (default: speech.margin_feature)",
    )
    parser.add_argument(
        "--no-word-check",
        action="store_true",
        help="calibrate without the per-word margin (min_word_margin stays off)",
    )
    parser.add_argument(
        "--noise-span",
        choices=("speech", "recording"),
        default="speech",
        help="the noise covers the speech only (default) or the whole recording",
    )
    parser.add_argument(
        "--regimes",
        action="store_true",
        help="fit the clean trials' thresholds (margin_mid*) and the noisy trials' "
        "(noisy_margin_mid*, with speech.noisy_below_db telling them apart) separately",
    )
    parser.add_argument(
        "--word-margin-only",
        action="store_true",
        help="with --trials of a run made with the thresholds in force and word_check on: "
        "fit min_word_margin alone (fit_word_margin)",
    )
    parser.add_argument(
        "--slot-margin-only",
        action="store_true",
        help="with --trials of a run made with the thresholds in force and slot_check on "
        "(slot_margin_mid -99: recorded only): fit slot_margin_mid alone (fit_slot_margin)",
    )
    parser.add_argument(
        "--wrong-cost",
        type=float,
        default=2.0,
        help="--word-margin-only / --slot-margin-only: a wrong accept costs this many "
        "rejections (default 2)",
    )
    args = parser.parse_args(argv)
    if args.slot_margin_only:
        if not args.trials:
            parser.error("--slot-margin-only needs --trials FILE")
        with open(args.trials, encoding="utf-8") as fh:
            recorded = json.load(fh)["trials"]
        from ...config import default_config

        sc = default_config()["speech"]
        fit = fit_slot_margin(
            recorded,
            args.max_false_accept,
            args.wrong_cost,
            float(sc["margin_scale"]),
            float(sc["reject_below"]),
        )
        print(json.dumps(fit, indent=2))
        return 0
    if args.word_margin_only:
        if not args.trials:
            parser.error("--word-margin-only needs --trials FILE")
        with open(args.trials, encoding="utf-8") as fh:
            recorded = json.load(fh)["trials"]
        fit = fit_word_margin(recorded, args.max_false_accept, args.wrong_cost)
        print(json.dumps(fit, indent=2))
        return 0
    from .bench import parse_sets

    overrides = NO_REJECTION + parse_sets(parser, args.set)
    if args.margin_feature:
        # (the recognizer then measures the span margin in whole-segment decodes too)
        overrides += (("margin_feature", args.margin_feature),)
    if args.streaming != "config":
        overrides += (("streaming", args.streaming == "on"),)
    if args.trials:
        with open(args.trials, encoding="utf-8") as fh:
            trials = json.load(fh)["trials"]
    else:
        from .bench import run_asr_bench

        trials = run_asr_bench(args.quick, 0, overrides, args.noise_span)["trials"]
        if args.json:
            with open(args.json, "w", encoding="utf-8") as fh:
                json.dump({"trials": trials}, fh)
    from ...config import default_config

    sc = default_config()["speech"]
    fixed = {
        "margin_scale": float(sc["margin_scale"]),
        "reject_below": float(sc["reject_below"]),
        "margin_feature": args.margin_feature or str(sc["margin_feature"]),
    }
    if args.regimes:
        print(json.dumps(calibrate_regimes(trials, args.max_false_accept, **fixed), indent=2))
        return 0
    result = calibrate(trials, args.max_false_accept, not args.no_word_check, **fixed)
    keys = (
        "margin_mid",
        "margin_mid_per_s",
        "max_unmatched_s",
        "min_word_margin",
        "margin_mid_short_per_s",
    )
    current = {k: float(sc[k]) for k in keys}
    result["current_defaults"] = {
        "thresholds": current,
        "held_out_half": apply_thresholds(
            [t for t in trials if split_half(t) == "test"],
            current["margin_mid"],
            current["margin_mid_per_s"],
            current["max_unmatched_s"],
            min_word_margin=current["min_word_margin"],
            margin_mid_short_per_s=current["margin_mid_short_per_s"],
            **fixed,
        ),
    }
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
