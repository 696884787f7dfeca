"""Speech synthesis: pyttsx3 (espeak-ng) rendered to a buffer and played with sounddevice.

pyttsx3's ``say()`` shells out to ``aplay`` and replays the last file it saved, so this speaker
never calls it: each line is rendered with ``save_to_file`` into a fresh temporary WAV, read
into memory, and played with ``sounddevice.play`` (non-blocking; a new line cuts the previous
one). :meth:`TtsSpeaker.say` returns when the audio ends on the loop clock (its duration),
which the Session passes to the source's ``pause`` (half duplex).
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import wave
from typing import Any

import numpy as np

from .base import NoAudioDeviceError, Speaker, SpeechError, speech_config

__all__ = ["render_pyttsx3", "TtsSpeaker"]


def render_pyttsx3(engine: Any, text: str) -> tuple[np.ndarray, int]:
    """Render ``text`` with a pyttsx3 engine: (int16 samples, sample rate)."""
    last_error: Exception | None = None
    for _attempt in range(3):  # the espeak driver occasionally finishes before writing
        fd, path = tempfile.mkstemp(suffix=".wav", prefix="tourguide-tts-")
        os.close(fd)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # the driver prints "Audio saved"
                engine.save_to_file(text, path)
                engine.runAndWait()
            with wave.open(path, "rb") as w:
                rate, channels = w.getframerate(), w.getnchannels()
                x = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")
            if channels > 1:
                x = x.reshape(-1, channels).mean(axis=1).astype(np.int16)
            if len(x) or not text.strip():
                return x.copy(), rate
            last_error = SpeechError("empty audio")
        except (wave.Error, EOFError) as exc:
            last_error = exc
        finally:
            try:
                os.unlink(path)
            except OSError:
                pass
    raise SpeechError(f"pyttsx3 produced no audio for {text!r} ({last_error})")


class TtsSpeaker(Speaker):
    """pyttsx3 → buffer → sounddevice. ``voice`` (pyttsx3 voice id or name fragment, "" for
    the default), ``rate`` (words per minute), ``device`` (sounddevice output, "" default).
    ``play=False`` renders without playing (tests, machines without audio).

    Raises :class:`NoAudioDeviceError` at construction when ``play`` and no output exists.
    """

    def __init__(
        self, voice: str = "", rate: int = 160, device: str | int | None = None, play: bool = True
    ) -> None:
        try:
            import pyttsx3
        except ImportError as exc:  # pragma: no cover
            raise SpeechError("pyttsx3 is not installed: pip install 'tourguide[speech]'") from exc
        self._sd = None
        if play:
            try:
                import sounddevice as sd

                sd.query_devices(device, kind="output")
            except Exception as exc:  # PortAudioError, ValueError, OSError
                raise NoAudioDeviceError(
                    f"no audio output device for speech ({exc}); "
                    "use `--speaker text` to print the chair's lines or `--speaker silent`"
                ) from exc
            self._sd = sd
        try:
            self.engine = pyttsx3.init()
        except Exception as exc:  # pyttsx3 raises RuntimeError/OSError without libespeak-ng1
            raise SpeechError(
                f"pyttsx3 could not start ({exc}); install Debian's libespeak-ng1"
            ) from exc
        self.engine.setProperty("rate", rate)
        if voice:
            matches = [
                v.id for v in self.engine.getProperty("voices") if voice in (v.id, v.name)
            ] or [v.id for v in self.engine.getProperty("voices") if voice in v.id]
            if not matches:
                raise SpeechError(f"speech.tts_voice: no pyttsx3 voice matches {voice!r}")
            self.engine.setProperty("voice", matches[0])
        self.device = device
        self.last_audio: np.ndarray | None = None
        self.last_rate = 0

    @classmethod
    def from_config(cls, config: dict[str, Any] | None) -> TtsSpeaker:
        sc = speech_config(config)
        return cls(
            voice=str(sc.get("tts_voice", "")),
            rate=int(sc.get("tts_rate", 160)),
            device=sc.get("output_device", "") or None,
        )

    def say(self, text: str, time: float) -> float:
        x, rate = render_pyttsx3(self.engine, text)
        self.last_audio, self.last_rate = x, rate
        if self._sd is not None and len(x):
            self._sd.play(x, rate, device=self.device)
        return time + len(x) / float(rate or 1)

    def close(self) -> None:
        if self._sd is not None:
            try:
                self._sd.stop()
            except Exception:  # pragma: no cover - device already gone
                pass
