"""Spectral subtraction for whole-utterance decodes (16 kHz int16 samples).

pocketsphinx's own ``remove_noise`` (on by default) tracks the noise floor from the start of
each utterance; a noise that is as old as the utterance is learnt late. For an utterance that
is decoded whole (``speech.streaming = false``, the cold-start and rescue re-decodes of the
streaming recognizer) the noise spectrum can be estimated from the utterance itself:

1. STFT, 32 ms Hann frames, 8 ms hop;
2. the noise power per frequency bin is the ``NOISE_PERCENTILE``-th percentile of the bin's
   power over the louder frames (the 60% above the 40th percentile of frame energy: the faint
   padding the SAD adds around the speech is left out);
3. the utterance's SNR estimate is the median louder frame's energy over the noise's total
   power (dB); only below ``below_db`` is anything changed (clean speech has quiet frames too,
   and subtracting them costs accuracy: measured, docs/benchmarks.md "Speech" fifth pass);
4. power-domain subtraction with over-subtraction ``alpha`` and a spectral floor ``floor``
   (gain = max(1 - alpha N / P, floor)), inverse STFT with the noisy phase.

The 10th percentile of a bin's power is about a tenth of white noise's mean power there, so
with ``alpha = 2`` this is a mild subtraction (~1.5 dB less noise between words). Measured
offline (37 sentences at 10 dB white noise, whole-segment decode, no rejection): 32 -> 36
right; subtracting the noise's mean power instead (alpha ~ 9.5) gave 31 and cost 4 of 36
clean sentences; babble was not helped (27 -> 25), hence the gate.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NoiseEstimate", "StreamingSubtractor", "estimate_noise", "spectral_subtract"]

FRAME = 512
HOP = 128
NOISE_PERCENTILE = 10.0


class NoiseEstimate:
    """The noise power spectrum (``power``, per rfft bin of a 512-sample frame) and the SNR
    estimate (dB) of one utterance."""

    def __init__(self, power: np.ndarray, snr_db: float) -> None:
        self.power = power
        self.snr_db = snr_db


def _stft(x: np.ndarray):
    from scipy.signal import stft

    return stft(x, fs=16000, nperseg=FRAME, noverlap=FRAME - HOP)[2]


def estimate_noise(x: np.ndarray) -> NoiseEstimate | None:
    """The noise estimate of samples ``x`` (None when too short for a spectrum: < 0.1 s)."""
    x = np.asarray(x, dtype=float)
    if len(x) < 1600:
        return None
    p = np.abs(_stft(x)) ** 2
    energy = p.sum(axis=0)
    loud = energy > np.percentile(energy, 40.0)
    if loud.sum() < 3:
        return None
    noise = np.percentile(p[:, loud], NOISE_PERCENTILE, axis=1)
    total = float(noise.sum())
    snr = 10.0 * np.log10(float(np.median(energy[loud])) / total) if total > 0 else 99.0
    return NoiseEstimate(noise, snr)


def spectral_subtract(
    x: np.ndarray, below_db: float, alpha: float = 2.0, floor: float = 0.05
) -> tuple[np.ndarray, float]:
    """``(samples, snr_db)``: ``x`` (int16) with the noise estimated from itself subtracted
    when its SNR estimate is below ``below_db`` dB, else ``x`` unchanged; ``snr_db`` is the
    estimate (99 when none could be made)."""
    from scipy.signal import istft

    x = np.asarray(x, dtype=np.int16)
    est = estimate_noise(x)
    if est is None:
        return x, 99.0
    if est.snr_db >= below_db:
        return x, est.snr_db
    z = _stft(x.astype(float))
    p = np.abs(z) ** 2
    gain = np.maximum(1.0 - alpha * est.power[:, None] / np.maximum(p, 1e-9), floor)
    y = istft(np.sqrt(gain) * z, fs=16000, nperseg=FRAME, noverlap=FRAME - HOP)[1][: len(x)]
    if len(y) < len(x):
        y = np.concatenate([y, np.zeros(len(x) - len(y))])
    return np.clip(np.round(y), -32768, 32767).astype(np.int16), est.snr_db


class StreamingSubtractor:
    """Spectral subtraction of a stream with a fixed noise estimate (the streamed rescue's
    input: the noise is estimated from the utterance's first second, :func:`estimate_noise`,
    and subtracted from everything fed after it).

    The same STFT as :func:`spectral_subtract` (512-sample periodic Hann frames, 128-sample
    hop, scipy's scaling so ``noise.power`` applies as estimated) and the same gain,
    ``max(1 - alpha N / P, floor)`` on the power, noisy phase; weighted overlap-add divided by
    the summed squared windows (scipy's istft; exact at the stream's start too). ``feed`` returns the samples
    that are final (every frame covering them has been processed): the output lags the input
    by at most ``FRAME`` samples; ``flush`` returns the rest (the last frames zero-padded).
    Output length equals input length over ``feed`` + ``flush``."""

    def __init__(self, noise: NoiseEstimate, alpha: float = 2.0, floor: float = 0.05) -> None:
        from scipy.signal import get_window

        self.win = get_window("hann", FRAME)  # periodic, as scipy's stft
        self.win2 = self.win**2
        self.scale = 1.0 / float(self.win.sum())
        self.noise_alpha = alpha * np.asarray(noise.power, dtype=float)
        self.floor = floor
        # samples not yet covered by all their frames, from stream index ``self._base``
        self._buf = np.zeros(0)
        self._out = np.zeros(0)
        self._wsum = np.zeros(0)
        self._n_in = 0
        self._n_out = 0
        self._next = -(FRAME - HOP)  # start (stream index) of the next frame to process

    def _frames(self, end: int) -> None:
        """Process every frame starting at ``self._next`` whose last sample is < ``end``
        (stream indices; samples before 0 and at/after ``self._n_in`` are zeros)."""
        starts = np.arange(self._next, end - FRAME + 1, HOP)
        if len(starts) == 0:
            return
        base = self._n_out  # stream index of self._buf[0] and self._out[0]
        lo = min(0, int(starts[0]) - base)
        hi = int(starts[-1]) + FRAME - base
        pad = np.zeros(hi - lo)
        avail = self._buf[: max(0, min(len(self._buf), hi))]
        pad[-lo : -lo + len(avail)] = avail
        idx = (starts - base - lo)[:, None] + np.arange(FRAME)[None, :]
        z = np.fft.rfft(pad[idx] * self.win, axis=1) * self.scale
        p = np.abs(z) ** 2
        gain = np.sqrt(
            np.maximum(1.0 - self.noise_alpha[None, :] / np.maximum(p, 1e-9), self.floor)
        )
        # back to the windowed frame, windowed again for the overlap-add (as scipy's istft)
        y = np.fft.irfft(z * gain, n=FRAME, axis=1) / self.scale * self.win
        need = hi
        if len(self._out) < need:
            self._out = np.concatenate([self._out, np.zeros(need - len(self._out))])
            self._wsum = np.concatenate([self._wsum, np.zeros(need - len(self._wsum))])
        for k, s in enumerate(starts):
            a = int(s) - base
            seg = slice(max(0, a), a + FRAME)
            off = max(0, -a)
            self._out[seg] += y[k, off:]
            self._wsum[seg] += self.win2[off:]
        self._next = int(starts[-1]) + HOP

    def _release(self, upto: int) -> np.ndarray:
        """Samples of stream indices [n_out, upto) as int16, dropped from the buffers."""
        k = max(0, min(upto, self._n_in) - self._n_out)
        w = self._wsum[:k]
        y = np.where(w > 1e-6, self._out[:k] / np.maximum(w, 1e-6), 0.0)
        self._out, self._wsum, self._buf = self._out[k:], self._wsum[k:], self._buf[k:]
        self._n_out += k
        return np.clip(np.round(y), -32768, 32767).astype(np.int16)

    def feed(self, samples: np.ndarray) -> np.ndarray:
        """Add int16 samples; returns the denoised samples that are now final."""
        x = np.asarray(samples, dtype=float)
        self._buf = np.concatenate([self._buf, x])
        self._n_in += len(x)
        self._frames(self._n_in)
        # a sample is final once no later frame covers it: before the next frame's start
        return self._release(self._next)

    def flush(self) -> np.ndarray:
        """The remaining samples (frames past the end see zeros)."""
        self._frames(self._n_in + FRAME - HOP)
        return self._release(self._n_in)
