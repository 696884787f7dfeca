"""Audio in: WAV files (read, convert, validate), the sounddevice microphone, espeak-ng
synthesis, and noise mixing for tests and benchmarks.

All audio inside the speech front end is **16 kHz mono int16** (``SAMPLE_RATE``), handled as
numpy arrays of samples; times are seconds. A file at another rate is resampled (polyphase,
scipy) and a stereo file is averaged to mono when ``convert`` is true, else rejected with a
message naming the file and what was found.
"""

from __future__ import annotations

import math
import queue
import shutil
import subprocess
import wave
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from .base import NoAudioDeviceError, SpeechError

__all__ = [
    "SAMPLE_RATE",
    "read_wav",
    "write_wav",
    "resample",
    "to_int16",
    "add_noise",
    "babble_noise",
    "pad_with_noise",
    "EspeakSynth",
    "Microphone",
    "FrameSource",
    "ArrayFrames",
]

#: The one sample rate of the speech front end (Hz).
SAMPLE_RATE = 16000


def to_int16(x: np.ndarray) -> np.ndarray:
    """Float samples (int16 scale) rounded and clipped to int16."""
    return np.clip(np.rint(np.asarray(x, dtype=float)), -32768, 32767).astype(np.int16)


def resample(x: np.ndarray, rate_in: int, rate_out: int = SAMPLE_RATE) -> np.ndarray:
    """Resample float samples from ``rate_in`` to ``rate_out`` Hz (polyphase filter)."""
    if rate_in == rate_out:
        return np.asarray(x, dtype=float)
    from scipy.signal import resample_poly

    f = Fraction(rate_out, rate_in).limit_denominator(1000)
    return resample_poly(np.asarray(x, dtype=float), f.numerator, f.denominator)


def read_wav(path: str | Path, *, convert: bool = True) -> np.ndarray:
    """Read a 16-bit PCM WAV as 16 kHz mono int16 samples.

    With ``convert`` (default) other rates are resampled and multi-channel audio averaged to
    mono; without it such files are rejected. 8-bit, 24-bit and 32-bit PCM are converted too.
    Raises :class:`SpeechError` naming the file for anything unreadable.
    """
    path = Path(path)
    try:
        with wave.open(str(path), "rb") as w:
            channels, width, rate, n = (
                w.getnchannels(),
                w.getsampwidth(),
                w.getframerate(),
                w.getnframes(),
            )
            raw = w.readframes(n)
    except FileNotFoundError:
        raise SpeechError(f"{path}: no such WAV file") from None
    except (wave.Error, EOFError, OSError) as exc:
        raise SpeechError(f"{path}: not a readable PCM WAV file ({exc})") from exc
    if not convert and (rate != SAMPLE_RATE or channels != 1 or width != 2):
        raise SpeechError(
            f"{path}: expected 16 kHz mono 16-bit audio, found {rate} Hz, {channels} channel(s), "
            f"{8 * width}-bit (convert with: sox IN.wav -r 16000 -c 1 -b 16 OUT.wav)"
        )
    if width == 1:
        x = (np.frombuffer(raw, dtype=np.uint8).astype(float) - 128.0) * 256.0
    elif width == 2:
        x = np.frombuffer(raw, dtype="<i2").astype(float)
    elif width == 3:
        b = np.frombuffer(raw, dtype=np.uint8).reshape(-1, 3).astype(np.int32)
        v = b[:, 0] | (b[:, 1] << 8) | (b[:, 2] << 16)
        v = np.where(v >= 1 << 23, v - (1 << 24), v)
        x = v.astype(float) / 256.0
    elif width == 4:
        x = np.frombuffer(raw, dtype="<i4").astype(float) / 65536.0
    else:  # pragma: no cover - wave rejects other widths itself
        raise SpeechError(f"{path}: unsupported sample width {width} bytes")
    if channels > 1:
        x = x[: len(x) // channels * channels].reshape(-1, channels).mean(axis=1)
    if rate <= 0:
        raise SpeechError(f"{path}: invalid sample rate {rate}")
    return to_int16(resample(x, rate, SAMPLE_RATE))


def write_wav(path: str | Path, samples: np.ndarray, rate: int = SAMPLE_RATE) -> None:
    """Write int16 mono samples as a PCM WAV file."""
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(to_int16(samples).astype("<i2").tobytes())


def add_noise(
    speech: np.ndarray,
    snr_db: float,
    rng: np.random.Generator,
    kind: str = "white",
    babble: np.ndarray | None = None,
) -> np.ndarray:
    """``speech`` plus noise at ``snr_db`` dB (signal power measured over the samples louder
    than 1% of the peak, i.e. the speech itself, not the padding). ``kind`` is "white" or
    "babble" (``babble`` supplies the noise signal; it is tiled to length)."""
    s = np.asarray(speech, dtype=float)
    active = np.abs(s) > 0.01 * max(1.0, np.abs(s).max())
    p_signal = float(np.mean(s[active] ** 2)) if active.any() else 0.0
    if kind == "white":
        noise = rng.normal(0.0, 1.0, len(s))
    elif kind == "babble":
        if babble is None or len(babble) == 0:
            raise ValueError("babble noise needs a babble signal")
        reps = int(math.ceil(len(s) / len(babble)))
        start = int(rng.integers(0, len(babble)))
        noise = np.roll(np.tile(np.asarray(babble, dtype=float), reps), -start)[: len(s)]
    else:
        raise ValueError(f"unknown noise kind {kind!r} (white or babble)")
    p_noise = float(np.mean(noise**2)) or 1.0
    gain = math.sqrt(p_signal / (p_noise * 10.0 ** (snr_db / 10.0))) if p_signal else 0.0
    return s + gain * noise


def babble_noise(talkers: list[np.ndarray]) -> np.ndarray:
    """Babble: several talkers' speech summed (each normalized to unit power), silence cut."""
    if not talkers:
        raise ValueError("babble needs at least one talker")
    n = max(len(t) for t in talkers)
    out = np.zeros(n)
    for t in talkers:
        t = np.asarray(t, dtype=float)
        t = t[np.abs(t) > 0.01 * max(1.0, np.abs(t).max())]
        if len(t) == 0:
            continue
        t = t / math.sqrt(np.mean(t**2))
        out += np.resize(t, n)
    return out


def pad_with_noise(
    speech: np.ndarray,
    rng: np.random.Generator,
    before_s: float = 0.5,
    after_s: float = 0.5,
    level: float = 30.0,
) -> np.ndarray:
    """Surround ``speech`` with ``before_s``/``after_s`` seconds of faint white noise and add
    the same noise under it (``level``: standard deviation in int16 units, about -60 dBFS).
    Pure digital silence hurts recognition; real microphones never deliver it."""
    s = np.asarray(speech, dtype=float)
    out = np.concatenate(
        [np.zeros(int(before_s * SAMPLE_RATE)), s, np.zeros(int(after_s * SAMPLE_RATE))]
    )
    return out + rng.normal(0.0, level, len(out))


@dataclass
class EspeakSynth:
    """espeak-ng as a synthesizer: text → 16 kHz mono float samples (int16 scale).

    ``voice`` is an espeak-ng voice name ("en-us", "en-us+f2", "en+m3" ...), ``rate`` words
    per minute. Requires the espeak-ng program (Debian package espeak-ng).
    """

    voice: str = "en-us"
    rate: int = 160
    executable: str = "espeak-ng"

    def __post_init__(self) -> None:
        if shutil.which(self.executable) is None:
            raise SpeechError(
                f"{self.executable} is not installed (run scripts/install-debian-packages.sh)"
            )

    def synthesize(self, text: str) -> np.ndarray:
        """Samples of ``text`` spoken with this voice (16 kHz, float, int16 scale)."""
        proc = subprocess.run(
            [self.executable, "-v", self.voice, "-s", str(self.rate), "--stdout", text],
            capture_output=True,
            check=False,
        )
        if proc.returncode != 0 or len(proc.stdout) < 44:
            raise SpeechError(
                f"espeak-ng failed for voice {self.voice!r}: {proc.stderr.decode(errors='replace')}"
            )
        data = proc.stdout
        # espeak-ng writes a WAV header with unknown lengths to a pipe: parse the fmt chunk,
        # take everything after the data chunk header.
        rate = int.from_bytes(data[24:28], "little")
        idx = data.find(b"data")
        pcm = data[idx + 8 :] if idx >= 0 else data[44:]
        x = np.frombuffer(pcm[: len(pcm) // 2 * 2], dtype="<i2").astype(float)
        return resample(x, rate, SAMPLE_RATE)


class FrameSource:
    """Audio delivered in chunks: ``read(max_samples)`` returns the samples available now
    (int16, possibly empty) without blocking; ``finished`` is True at the end of the input."""

    def read(self, max_samples: int | None = None) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    @property
    def finished(self) -> bool:
        return False

    def close(self) -> None:
        """Release the device."""


class ArrayFrames(FrameSource):
    """Samples from an array, released in step with the loop clock: ``read_until(t)`` gives
    the samples up to time ``t`` (s) after ``t0``; ``read()`` gives everything that is left.
    With ``realtime`` false ``read_until`` ignores ``t`` and returns all remaining samples."""

    def __init__(self, samples: np.ndarray, t0: float = 0.0, realtime: bool = True) -> None:
        self.samples = to_int16(samples)
        self.t0 = t0
        self.realtime = realtime
        self.pos = 0

    def read_until(self, t: float) -> np.ndarray:
        end = len(self.samples)
        if self.realtime:
            end = min(end, max(self.pos, int((t - self.t0) * SAMPLE_RATE)))
        out = self.samples[self.pos : end]
        self.pos = end
        return out

    def read(self, max_samples: int | None = None) -> np.ndarray:
        end = len(self.samples) if max_samples is None else self.pos + max_samples
        out = self.samples[self.pos : end]
        self.pos += len(out)
        return out

    @property
    def finished(self) -> bool:
        return self.pos >= len(self.samples)


class Microphone(FrameSource):
    """The default (or named) sounddevice input at 16 kHz mono. PortAudio's callback thread
    pushes blocks into a queue; :meth:`read` drains it without blocking.

    Raises :class:`NoAudioDeviceError` with advice when no input device exists.
    """

    def __init__(self, device: str | int | None = None, block_s: float = 0.03) -> None:
        try:
            import sounddevice as sd
        except (ImportError, OSError) as exc:
            raise NoAudioDeviceError(
                f"cannot use a microphone: sounddevice/PortAudio unavailable ({exc}); "
                "install libportaudio2, or use `--mic text` to type the guide's lines"
            ) from exc
        self._queue: queue.Queue[np.ndarray] = queue.Queue()
        self.overflows = 0

        def callback(indata, frames, time_info, status):  # PortAudio thread
            if status:
                self.overflows += 1
            self._queue.put(indata[:, 0].copy())

        try:
            self._stream = sd.InputStream(
                samplerate=SAMPLE_RATE,
                channels=1,
                dtype="int16",
                blocksize=int(block_s * SAMPLE_RATE),
                device=device,
                callback=callback,
            )
            self._stream.start()
        except Exception as exc:  # sd.PortAudioError, ValueError for a bad device
            try:
                n = len(sd.query_devices())
            except Exception:
                n = 0
            raise NoAudioDeviceError(
                f"cannot open the microphone ({exc}; {n} audio device(s) found): "
                "connect one or use `--mic text` (type the lines) or `--mic wav:FILE`"
            ) from exc

    def read(self, max_samples: int | None = None) -> np.ndarray:
        blocks = []
        while True:
            try:
                blocks.append(self._queue.get_nowait())
            except queue.Empty:
                break
        return np.concatenate(blocks) if blocks else np.zeros(0, dtype=np.int16)

    def close(self) -> None:
        stream = getattr(self, "_stream", None)
        if stream is not None:
            stream.stop()
            stream.close()
            self._stream = None
