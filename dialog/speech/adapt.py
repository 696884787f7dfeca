"""Acoustic-model adaptation (speaker/channel enrollment) for the pocketsphinx recognizer.

The standard CMU Sphinx remedy for a model that fits its speakers badly ("Adapting the
default acoustic model", cmusphinx tutorial): record the speakers saying known sentences,
collect the model's statistics on them with SphinxTrain's ``bw`` (Baum-Welch counts), and
estimate either one **MLLR** transform of the Gaussian means (``mllr_solve``: a 39x39 affine
map per feature stream, a few kB, loaded by the decoder's ``mllr`` option) or a **MAP**-adapted
copy of the model (``map_adapt``: new means/variances/mixture weights, a model directory for
``speech.pocketsphinx_hmm``).

The wheel's en-us model lacks two things ``bw`` needs: a text ``mdef`` (its is binary;
``pocketsphinx_mdef_convert -text`` writes one) and a ``mixture_weights`` file (it ships only
the 8-bit quantized ``sendump``; :func:`read_sendump` expands it to probabilities,
p = 1.0001^-(q << 10), and :func:`write_s3_array` writes them in the Sphinx-3 binary format).
Tools (Debian bookworm, ``scripts/install-debian-packages.sh``): ``sphinx_fe``
(sphinxbase-utils), ``bw``/``mllr_solve``/``map_adapt`` (sphinxtrain, in
``/usr/lib/sphinxtrain``) and ``pocketsphinx_mdef_convert`` (pocketsphinx).

Enrollment data is either a directory of WAV files with a transcript (``--wav-dir``: a real
speaker's recordings) or synthesized (``--synth``): sentences drawn at random (fixed seed)
from the compact recognition grammars, **excluding every sentence of the benchmark corpus**,
spoken by espeak-ng voices over faint noise (optionally at an SNR) so the benchmark's
sentences are never seen in enrollment.
"""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .base import SpeechError

__all__ = [
    "AdaptResult",
    "EnrollmentSet",
    "adapt_model",
    "enrollment_sentences",
    "expand_jsgf",
    "read_enrollment_dir",
    "read_sendump",
    "synthesize_enrollment",
    "write_s3_array",
]

#: where Debian's sphinxtrain installs bw, mllr_solve and map_adapt (not on PATH).
SPHINXTRAIN_DIR = Path("/usr/lib/sphinxtrain")
#: file names of an enrollment directory (one WAV per line of the transcript).
TRANSCRIPT = "enroll.transcription"
FILEIDS = "enroll.fileids"


# --------------------------------------------------------------------------- enrollment text


def _parse_rules(jsgf: str) -> dict[str, str]:
    """``<name> = body;`` rules of a JSGF text (the ``public`` keyword dropped)."""
    body = re.sub(r"(?m)^\s*(#JSGF.*|grammar .*;)\s*$", "", jsgf)
    rules: dict[str, str] = {}
    for m in re.finditer(r"(?:public\s+)?<([^>]+)>\s*=\s*(.*?);", body, flags=re.S):
        rules[m.group(1)] = " ".join(m.group(2).split())
    return rules


def _tokens(expr: str) -> list[str]:
    return re.findall(r"<[^>]+>|[()\[\]|]|[^\s()\[\]|<>]+", expr)


def expand_jsgf(jsgf: str, rng: np.random.Generator, root: str = "utterance") -> str:
    """One random sentence of a JSGF grammar (alternatives uniform, each optional ``[...]``
    taken with probability 1/2). Supports the subset the compact grammars use: rule
    references, ``|``, ``( )``, ``[ ]`` and words."""
    rules = _parse_rules(jsgf)
    if root not in rules:
        raise ValueError(f"JSGF has no rule <{root}>")

    def seq(toks: list[str], i: int) -> tuple[list[list[str]], int]:
        """Alternatives (each a list of items) up to a closing bracket; returns (alts, i)."""
        alts: list[list[str]] = [[]]
        while i < len(toks) and toks[i] not in (")", "]"):
            t = toks[i]
            if t == "|":
                alts.append([])
                i += 1
            elif t in ("(", "["):
                inner, j = seq(toks, i + 1)
                alts[-1].append((t, inner))  # type: ignore[arg-type]
                i = j + 1
            else:
                alts[-1].append(t)
                i += 1
        return alts, i

    def render(alts: list[list], depth: int) -> list[str]:
        if depth > 30:
            raise ValueError("JSGF recursion too deep")
        alt = alts[int(rng.integers(0, len(alts)))]
        out: list[str] = []
        for item in alt:
            if isinstance(item, tuple):
                kind, inner = item
                if kind == "[" and rng.random() < 0.5:
                    continue
                out += render(inner, depth + 1)
            elif item.startswith("<"):
                name = item[1:-1]
                if name == "VOID":
                    raise ValueError("<VOID> reached")
                out += render(seq(_tokens(rules[name]), 0)[0], depth + 1)
            else:
                out.append(item)
        return out

    return " ".join(render(seq(_tokens(rules[root]), 0)[0], 0))


def enrollment_sentences(
    n: int, seed: int = 0, exclude: set[str] | None = None
) -> list[tuple[str, str]]:
    """``n`` distinct (mode, sentence) pairs drawn from the compact recognition grammars of
    both modes (every place/object name of the word lists; navigation commands with the
    keyword), in proportion 2 tour : 1 navigation, none of them in ``exclude`` (default: every
    sentence of the benchmark corpus, in-grammar and out-of-grammar)."""
    from .corpus import IN_GRAMMAR, OUT_OF_GRAMMAR
    from .speech_grammar import compact_grammar_provider

    if exclude is None:
        exclude = {t for _m, t in IN_GRAMMAR} | set(OUT_OF_GRAMMAR)
    rng = np.random.default_rng(seed)
    jsgf = {m: compact_grammar_provider(m, (), ()).to_jsgf() for m in ("tour", "navigation")}
    out: list[tuple[str, str]] = []
    seen: set[str] = set()
    tries = 0
    while len(out) < n:
        tries += 1
        if tries > 100 * n + 1000:
            raise ValueError(f"could not draw {n} distinct enrollment sentences")
        mode = "navigation" if len(out) % 3 == 2 else "tour"
        s = expand_jsgf(jsgf[mode], rng)
        if s in exclude or s in seen:
            continue
        seen.add(s)
        out.append((mode, s))
    return out


# --------------------------------------------------------------------------- enrollment audio


@dataclass
class EnrollmentSet:
    """An enrollment directory: ``ids[i]``'s audio is ``directory/ids[i].wav`` (16 kHz mono
    int16), its words ``texts[i]`` (lower case, words of the recognition dictionary)."""

    directory: Path
    ids: list[str]
    texts: list[str]

    def write_lists(self) -> None:
        (self.directory / FILEIDS).write_text("".join(f"{i}\n" for i in self.ids))
        (self.directory / TRANSCRIPT).write_text(
            "".join(f"<s> {t} </s> ({i})\n" for i, t in zip(self.ids, self.texts, strict=True))
        )


def read_enrollment_dir(directory: str | Path) -> EnrollmentSet:
    """An enrollment directory of WAV files and ``enroll.transcription`` (lines
    ``<s> words </s> (ID)`` or ``ID words``; ``ID.wav`` next to it). WAVs at another rate or
    with several channels are converted to 16 kHz mono (``ID.wav`` is rewritten in a copy)."""
    d = Path(directory)
    tr = d / TRANSCRIPT
    if not tr.exists():
        raise SpeechError(f"{d}: no {TRANSCRIPT} (lines '<s> words </s> (ID)' or 'ID words')")
    ids, texts = [], []
    for k, line in enumerate(tr.read_text().splitlines(), 1):
        line = line.strip()
        if not line:
            continue
        m = re.match(r"^(?:<s>\s*)?(.*?)(?:\s*</s>)?\s*\(([^()]+)\)$", line)
        if m:
            text, uid = m.group(1), m.group(2)
        else:
            uid, _, text = line.partition(" ")
        text = " ".join(text.lower().split())
        if not text or not (d / f"{uid}.wav").exists():
            raise SpeechError(f"{tr}:{k}: expected words and an existing {uid}.wav")
        ids.append(uid)
        texts.append(text)
    if not ids:
        raise SpeechError(f"{tr}: no lines")
    return EnrollmentSet(d, ids, texts)


#: noise conditions of synthesized enrollment ("mixed" cycles the three per utterance).
CONDITIONS = ("clean", "white", "babble")


def synthesize_enrollment(
    out_dir: str | Path,
    n: int = 120,
    seed: int = 0,
    voices: tuple[str, ...] | None = None,
    rates: tuple[int, ...] = (150, 170, 140, 180),
    noise: str = "clean",
    snr_db: float | tuple[float, ...] = 10.0,
    babble_tracks: int = 1,
) -> EnrollmentSet:
    """``n`` enrollment utterances (:func:`enrollment_sentences`, ``seed``) spoken by espeak-ng,
    voice ``k % len(voices)``, rate cycled per round of voices, each padded with 0.6 s before
    and 1.2 s after and faint white noise (std 30 int16 units) like the benchmark's trials.
    ``noise``: "clean", "white" or "babble" (babble of six other enrollment sentences by other
    voices, never the benchmark's talkers) at ``snr_db`` dB over the speech, or "mixed" (the
    three in turn). ``snr_db`` may be several SNRs (dB), cycled over the noisy utterances
    (multi-condition enrollment). ``babble_tracks``: how many different babbles (each of six
    further enrollment sentences, so track 0 is the one babble of ``babble_tracks = 1``) the
    babble utterances cycle through: one babble heard under every utterance is a single
    noise to learn, several are closer to a babble never heard. Written as
    ``out_dir/eNNNN.wav`` plus the transcript and file list."""
    from .audio import SAMPLE_RATE, EspeakSynth, add_noise, babble_noise, write_wav
    from .corpus import VOICES

    if noise not in (*CONDITIONS, "mixed"):
        raise SpeechError(f"adapt: noise must be clean, white, babble or mixed, got {noise!r}")
    conds = CONDITIONS if noise == "mixed" else (noise,)
    snrs = (float(snr_db),) if isinstance(snr_db, int | float) else tuple(map(float, snr_db))
    if not snrs:
        raise SpeechError("adapt: at least one SNR is needed")
    voices = tuple(voices or VOICES)
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    if babble_tracks < 1:
        raise SpeechError(f"adapt: babble_tracks must be >= 1, got {babble_tracks}")
    rng = np.random.default_rng(seed + 1)
    # (drawn in order: the first n + 6 are the same whatever babble_tracks is)
    sentences = enrollment_sentences(n + 6 * babble_tracks, seed)
    synths: dict[tuple[str, int], EspeakSynth] = {}

    def synth(text: str, k: int) -> np.ndarray:
        voice, rate = voices[k % len(voices)], rates[(k // len(voices)) % len(rates)]
        return synths.setdefault((voice, rate), EspeakSynth(voice, rate)).synthesize(text)

    babbles: list[np.ndarray] = []
    if "babble" in conds:
        for j in range(babble_tracks):
            talkers = sentences[n + 6 * j : n + 6 * j + 6]
            babbles.append(
                babble_noise([synth(t, 7 * (6 * j + k) + 3) for k, (_m, t) in enumerate(talkers)])
            )
    ids, texts = [], []
    n_noisy = n_babble = 0
    for k, (_mode, text) in enumerate(sentences[:n]):
        x = synth(text, k)
        cond = conds[k % len(conds)]
        if cond != "clean":
            babble = babbles[n_babble % len(babbles)] if cond == "babble" else None
            x = add_noise(x, snrs[n_noisy % len(snrs)], rng, cond, babble)
            n_noisy += 1
            n_babble += cond == "babble"
        y = np.concatenate([np.zeros(int(0.6 * SAMPLE_RATE)), x, np.zeros(int(1.2 * SAMPLE_RATE))])
        y = y + rng.normal(0.0, 30.0, len(y))
        uid = f"e{k:04d}"
        write_wav(d / f"{uid}.wav", y)
        ids.append(uid)
        texts.append(text)
    es = EnrollmentSet(d, ids, texts)
    es.write_lists()
    return es


# --------------------------------------------------------------------------- model files


def read_sendump(path: str | Path, n_sen: int) -> np.ndarray:
    """Mixture weights (n_sen, n_feat, n_density) float probabilities from a pocketsphinx
    ``sendump`` (8-bit quantized -log weights, layout as pocketsphinx's ``read_sendump``: title
    and header strings, then #densities and #senones when ``cluster_count`` is 0, then per
    feature and density one byte per senone; p = 1.0001^-(q << mixw_shift))."""
    data = Path(path).read_bytes()
    off = 0

    def rd_int() -> int:
        nonlocal off
        (v,) = struct.unpack_from("<i", data, off)
        off += 4
        return v

    n_feat, n_clust, shift, bits = 0, 0, 10, 8
    n = rd_int()
    if not 0 < n < 1000:
        raise SpeechError(f"{path}: not a little-endian sendump (title length {n})")
    off += n
    while True:
        n = rd_int()
        if n == 0:
            break
        line = data[off : off + n].rstrip(b"\0").decode("latin-1")
        off += n
        key, _, val = line.partition(" ")
        if key == "feature_count":
            n_feat = int(val)
        elif key == "cluster_count":
            n_clust = int(val)
        elif key == "mixw_shift":
            shift = int(val)
        elif key == "cluster_bits":
            bits = int(val)
    if n_clust != 0 or bits != 8:
        raise SpeechError(f"{path}: clustered/4-bit sendump not supported")
    n_density, cols = rd_int(), rd_int()
    if cols != n_sen or n_feat <= 0:
        raise SpeechError(f"{path}: {cols} senones x {n_feat} streams, expected {n_sen}")
    q = np.frombuffer(data, dtype=np.uint8, count=n_feat * n_density * n_sen, offset=off)
    q = q.reshape(n_feat, n_density, n_sen).astype(np.float64)
    p = np.power(1.0001, -(q * (1 << shift)))
    p /= p.sum(axis=1, keepdims=True)
    return np.ascontiguousarray(p.transpose(2, 0, 1))


def write_s3_array(path: str | Path, arr: np.ndarray) -> None:
    """A Sphinx-3 binary parameter file (``s3`` header, byte-order magic, dimensions, total
    count, float32 data; no checksum) of a 3-d array, as SphinxTrain's ``s3mixw`` reads it."""
    arr = np.ascontiguousarray(arr, dtype="<f4")
    if arr.ndim != 3:
        raise ValueError("expected a 3-d array")
    head = b"s3\nversion 1.0\n"
    pad = (4 - (len(head) + len(b"endhdr\n")) % 4) % 4
    head += b" " * pad + b"endhdr\n"
    d1, d2, d3 = arr.shape
    body = struct.pack("<i", 0x11223344) + struct.pack("<4I", d1, d2, d3, arr.size)
    # no "chksum0" attribute: readers then expect no checksum after the data
    Path(path).write_bytes(head + body + arr.tobytes())


# --------------------------------------------------------------------------- adaptation


@dataclass
class AdaptResult:
    """What :func:`adapt_model` wrote: ``mllr`` (the transform file, for ``speech.
    pocketsphinx_mllr``) and/or ``hmm`` (a MAP-adapted model directory, for ``speech.
    pocketsphinx_hmm``), with the number of utterances bw aligned and the log files."""

    out_dir: Path
    method: str
    n_utterances: int
    n_aligned: int
    mllr: Path | None = None
    hmm: Path | None = None
    logs: dict[str, str] = field(default_factory=dict)


def _tool(name: str) -> str:
    path = shutil.which(name) or (
        str(SPHINXTRAIN_DIR / name) if (SPHINXTRAIN_DIR / name).exists() else None
    )
    if path is None:
        raise SpeechError(f"{name} is not installed (run scripts/install-debian-packages.sh)")
    return path


def _run(cmd: list[str], logs: dict[str, str], name: str) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    log = proc.stdout + proc.stderr
    logs[name] = log
    if proc.returncode != 0:
        tail = "\n".join(log.strip().splitlines()[-8:])
        raise SpeechError(f"{name} failed (exit {proc.returncode}):\n{tail}")
    return log


def _feat_params(hmm: Path) -> list[str]:
    """The model's ``feat.params`` as sphinx_fe/bw arguments (pairs)."""
    args: list[str] = []
    for line in (hmm / "feat.params").read_text().splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0].startswith("-"):
            args += parts
    return args


def _write_dict(words: set[str], base_dict: Path, out: Path) -> None:
    """The enrollment words' pronunciations: the recognizer's dictionary (every variant) plus
    espeak-ng-generated ones for words it lacks (:mod:`.pronounce`)."""
    from .pronounce import generate_pronunciation

    found: dict[str, list[str]] = {w: [] for w in words}
    for line in base_dict.read_text(errors="replace").splitlines():
        head = line.split(maxsplit=1)
        if not head:
            continue
        base = re.sub(r"\(\d+\)$", "", head[0])
        if base in found and len(head) == 2:
            found[base].append(head[1].split("#")[0].strip())
    lines = []
    for w in sorted(found):
        prons = found[w] or [" ".join(generate_pronunciation(w))]
        for k, p in enumerate(prons):
            lines.append(f"{w if k == 0 else f'{w}({k + 1})'} {p}")
    out.write_text("\n".join(lines) + "\n")


def adapt_model(
    enrollment: EnrollmentSet,
    out_dir: str | Path,
    method: str = "mllr",
    hmm: str | Path | None = None,
    dictionary: str | Path | None = None,
    work_dir: str | Path | None = None,
) -> AdaptResult:
    """Adapt ``hmm`` (default: the wheel's en-us model) to ``enrollment``: features with
    sphinx_fe (the model's feat.params), Baum-Welch counts with bw (batch CMN, as the model
    was trained), then ``method`` "mllr" (``out_dir/mllr_matrix``), "map" (``out_dir/hmm/``,
    a complete model directory) or "both". Raises :class:`SpeechError` naming the failing
    tool and the end of its log."""
    import pocketsphinx

    if method not in ("mllr", "map", "both"):
        raise SpeechError(f"adapt: method must be mllr, map or both, got {method!r}")
    model_root = Path(pocketsphinx.get_model_path()) / "en-us"
    hmm = Path(hmm or model_root / "en-us")
    dictionary = Path(dictionary or model_root / "cmudict-en-us.dict")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tmp_ctx = tempfile.TemporaryDirectory(prefix="tourguide-adapt-") if work_dir is None else None
    work = Path(work_dir or tmp_ctx.name)  # type: ignore[union-attr]
    work.mkdir(parents=True, exist_ok=True)
    logs: dict[str, str] = {}
    try:
        feat = _feat_params(hmm)
        # 1. features (MFCC files next to the work lists).
        (work / "mfc").mkdir(exist_ok=True)
        (work / "ctl").write_text("".join(f"{i}\n" for i in enrollment.ids))
        _run(
            [_tool("sphinx_fe"), "-argfile", str(hmm / "feat.params"), "-samprate", "16000", "-mswav", "yes",
             "-c", str(work / "ctl"), "-di", str(enrollment.directory), "-ei", "wav",
             "-do", str(work / "mfc"), "-eo", "mfc"],
            logs, "sphinx_fe",
        )  # fmt: skip
        # 2. model files bw reads: text mdef, float mixture weights.
        mdef_txt = work / "mdef.txt"
        _run(
            [_tool("pocketsphinx_mdef_convert"), "-text", str(hmm / "mdef"), str(mdef_txt)],
            logs, "pocketsphinx_mdef_convert",
        )  # fmt: skip
        n_sen = int(
            re.search(r"(\d+) n_tied_state", mdef_txt.read_text(errors="replace")[:2000])[1]
        )
        mixw = hmm / "mixture_weights"
        if not mixw.exists():
            mixw = work / "mixture_weights"
            write_s3_array(mixw, read_sendump(hmm / "sendump", n_sen))
        _write_dict(
            {w for t in enrollment.texts for w in t.split()}, dictionary, work / "enroll.dict"
        )
        (work / "lsn").write_text(
            "".join(
                f"<s> {t} </s> ({i})\n"
                for i, t in zip(enrollment.ids, enrollment.texts, strict=True)
            )
        )
        accum = work / "accum"
        accum.mkdir(exist_ok=True)
        fd = {feat[k]: feat[k + 1] for k in range(0, len(feat) - 1, 2)}
        log = _run(
            [_tool("bw"), "-hmmdir", str(hmm), "-moddeffn", str(mdef_txt),
             "-mixwfn", str(mixw), "-ts2cbfn", ".ptm.",
             "-feat", fd.get("-feat", "1s_c_d_dd"), "-svspec", fd.get("-svspec", ""),
             "-cmn", fd.get("-cmn", "batch"), "-agc", fd.get("-agc", "none"),
             "-varnorm", fd.get("-varnorm", "no"),
             "-dictfn", str(work / "enroll.dict"), "-fdictfn", str(hmm / "noisedict"),
             "-ctlfn", str(work / "ctl"), "-lsnfn", str(work / "lsn"),
             "-cepdir", str(work / "mfc"), "-cepext", "mfc",
             "-accumdir", str(accum)],
            logs, "bw",
        )  # fmt: skip
        failed = len(
            re.findall(r"(?i)final state not reached|failed to align|utterance.*skip", log)
        )
        result = AdaptResult(
            out, method, len(enrollment.ids), len(enrollment.ids) - failed, logs=logs
        )
        if method in ("mllr", "both"):
            mllr = out / "mllr_matrix"
            _run(
                [_tool("mllr_solve"), "-meanfn", str(hmm / "means"), "-varfn", str(hmm / "variances"),
                 "-outmllrfn", str(mllr), "-accumdir", str(accum)],
                logs, "mllr_solve",
            )  # fmt: skip
            result.mllr = mllr
        if method in ("map", "both"):
            mdir = out / "hmm"
            mdir.mkdir(exist_ok=True)
            for name in ("mdef", "feat.params", "noisedict", "transition_matrices"):
                if (hmm / name).exists():
                    shutil.copy2(hmm / name, mdir / name)
            _run(
                [_tool("map_adapt"), "-moddeffn", str(mdef_txt), "-ts2cbfn", ".ptm.",
                 "-meanfn", str(hmm / "means"), "-varfn", str(hmm / "variances"),
                 "-mixwfn", str(mixw), "-tmatfn", str(hmm / "transition_matrices"),
                 "-accumdir", str(accum),
                 "-mapmeanfn", str(mdir / "means"), "-mapvarfn", str(mdir / "variances"),
                 "-mapmixwfn", str(mdir / "mixture_weights"),
                 "-maptmatfn", str(mdir / "transition_matrices")],
                logs, "map_adapt",
            )  # fmt: skip
            result.hmm = mdir
        (out / "adapt.log").write_text("".join(f"==== {k}\n{v}\n" for k, v in logs.items()))
        return result
    finally:
        if tmp_ctx is not None:
            tmp_ctx.cleanup()


# --------------------------------------------------------------------------- generated models


@dataclass(frozen=True)
class ModelRecipe:
    """How a generated acoustic model is made from files in the repository: ``n`` synthesized
    enrollment sentences (:func:`enrollment_sentences`, ``seed``) spoken by ``voices`` (none of
    them a benchmark voice, so the bench never tests on an enrollment voice) with ``noise`` at
    the SNRs ``snr_db`` (dB, cycled), adapted by ``method`` ("map": a model directory).
    espeak-ng, sphinx_fe, bw and map_adapt are deterministic, so the same recipe on the same
    tools gives the same files (``tests/dialog/speech/test_adapt.py``)."""

    name: str
    n: int
    voices: tuple[str, ...]
    noise: str = "clean"
    snr_db: tuple[float, ...] = (10.0,)
    seed: int = 0
    method: str = "map"
    #: different babbles the babble utterances cycle through (:func:`synthesize_enrollment`)
    babble_tracks: int = 1

    def key(self) -> str:
        """A one-line description written next to the model (a stale model is rebuilt)."""
        tracks = f" babble_tracks={self.babble_tracks}" if self.babble_tracks != 1 else ""
        return (
            f"{self.name} n={self.n} voices={','.join(self.voices)} noise={self.noise} "
            f"snr={','.join(f'{s:g}' for s in self.snr_db)} seed={self.seed} method={self.method}"
            + tracks
        )


#: espeak-ng voices of the generated models' enrollment: variants the benchmark
#: (:data:`.corpus.VOICES`) and the simulator's guide (``speech.sim_voices``) do not use.
ENROLL_VOICES = ("en-us+f1", "en-us+m2", "en-us+f3", "en-us+m4", "en+f5", "en-us+m6")

#: named models ``speech.pocketsphinx_hmm = "generated:NAME"`` refers to.
RECIPES: dict[str, ModelRecipe] = {
    r.name: r
    for r in (
        ModelRecipe("espeak-map", 120, ENROLL_VOICES),
        ModelRecipe("espeak-map-mixed", 480, ENROLL_VOICES, "mixed", (5.0, 10.0, 15.0, 20.0)),
        ModelRecipe(
            "espeak-map-mixed-b8",
            480,
            ENROLL_VOICES,
            "mixed",
            (5.0, 10.0, 15.0, 20.0),
            babble_tracks=8,
        ),  # fmt: skip
    )
}
#: where generated models are written (inside the package: ``make setup`` builds them).
GENERATED_DIR = Path(__file__).resolve().parent / "adaptation" / "generated"
GENERATED_PREFIX = "generated:"


def generated_model_dir(name: str, root: Path | None = None) -> Path:
    """The directory of generated model ``name`` (its ``hmm/`` is the model)."""
    if name not in RECIPES:
        raise SpeechError(
            f"speech.pocketsphinx_hmm: no generated model {name!r} (known: {', '.join(RECIPES)})"
        )
    return (root or GENERATED_DIR) / name


def build_generated_model(name: str, root: Path | None = None, force: bool = False) -> Path:
    """Make generated model ``name`` when it is missing or its recipe changed (~2 min: synthesis
    and adaptation); returns its ``hmm`` directory. Writes into a temporary sibling directory
    and renames it, so a reader never sees a half-written model; concurrent builders are
    serialized by a lock file."""
    import fcntl

    out = generated_model_dir(name, root)  # raises for an unknown name
    recipe = RECIPES[name]
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        stamp = out / "recipe.txt"
        if not force and stamp.exists() and stamp.read_text().strip() == recipe.key():
            return out / "hmm"
        tmp = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=out.parent))
        try:
            with tempfile.TemporaryDirectory(prefix="tourguide-enroll-") as enroll_dir:
                enrollment = synthesize_enrollment(
                    enroll_dir, recipe.n, recipe.seed, recipe.voices, noise=recipe.noise,
                    snr_db=recipe.snr_db, babble_tracks=recipe.babble_tracks,
                )  # fmt: skip
                adapt_model(enrollment, tmp, recipe.method)
            (tmp / "recipe.txt").write_text(recipe.key() + "\n")
            if out.exists():
                shutil.rmtree(out)
            tmp.rename(out)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp)
    return out / "hmm"


def resolve_generated(setting: str, build: bool = True) -> str:
    """``"generated:NAME"`` as its model directory (built first when missing and ``build``);
    any other setting unchanged."""
    if not setting.startswith(GENERATED_PREFIX):
        return setting
    name = setting[len(GENERATED_PREFIX) :]
    hmm = generated_model_dir(name) / "hmm"
    stamp = hmm.parent / "recipe.txt"
    if (
        (hmm / "means").exists()
        and stamp.exists()
        and stamp.read_text().strip() == RECIPES[name].key()
    ):
        return str(hmm)
    if not build:
        raise SpeechError(
            f"speech.pocketsphinx_hmm = {setting!r}: {hmm} is missing; make it with "
            f"'tourguide adapt --generated {name}' (make setup does)"
        )
    import sys

    print(f"tourguide: generating the acoustic model {name!r} (once, ~2 min) ...", file=sys.stderr)
    try:
        return str(build_generated_model(name))
    except OSError as e:
        raise SpeechError(
            f"speech.pocketsphinx_hmm = {setting!r}: could not write {hmm.parent} ({e}); run "
            f"'tourguide adapt --synth {RECIPES[name].n} --method map -o DIR' and set "
            "speech.pocketsphinx_hmm=DIR/hmm"
        ) from e
