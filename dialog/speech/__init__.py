"""The speech front end: audio sources, speech activity detection, grammar ASR, TTS.

The interfaces (``UtteranceSource``, ``Speaker``, ``make_source``, ``make_speaker``) live in
:mod:`tourguide.dialog.speech.base`; each stage is its own small module (``audio``, ``sad``,
``asr``, ``pronounce``, ``tts``, ``pipeline``) imported only when used, so the text-only paths
never load pocketsphinx or sounddevice. See docs/speech.md.
"""

from .base import (
    NoAudioDeviceError,
    ScriptedTextSource,
    SilentSpeaker,
    Speaker,
    SpeechError,
    TextSpeaker,
    TypedLineSource,
    UtteranceSource,
    make_source,
    make_speaker,
)

__all__ = [
    "NoAudioDeviceError",
    "ScriptedTextSource",
    "SilentSpeaker",
    "Speaker",
    "SpeechError",
    "TextSpeaker",
    "TypedLineSource",
    "UtteranceSource",
    "make_source",
    "make_speaker",
]
