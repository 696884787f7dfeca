"""Pronunciations for words the dictionary lacks (dynamic vocabulary).

Labels learned on a tour ("Hemachandra's office", "the Stata lobby") must be recognizable in
navigation mode. A word found in the CMU dictionary shipped with pocketsphinx keeps its entry;
any other word is spoken by espeak-ng as IPA (``espeak-ng -q --ipa -v en-us WORD``) and the
IPA is mapped to the CMU (ARPAbet, stressless) phone set of the acoustic model.
"""

from __future__ import annotations

import functools
import re
import shutil
import subprocess

from .base import SpeechError

__all__ = ["ARPABET", "ipa_to_arpabet", "espeak_ipa", "generate_pronunciation"]

#: The 39 phones of the CMU dictionary (stress digits removed), as the en-us model knows them.
ARPABET = frozenset(
    "AA AE AH AO AW AY B CH D DH EH ER EY F G HH IH IY JH K L M N NG OW OY P R S SH T TH UH "
    "UW V W Y Z ZH".split()
)

# IPA (as espeak-ng writes it for en-us) → ARPAbet. Longest symbols are matched first.
_IPA: dict[str, tuple[str, ...]] = {
    # diphthongs and affricates
    "aɪə": ("AY", "ER"),
    "aʊə": ("AW", "ER"),
    "eɪ": ("EY",),
    "aɪ": ("AY",),
    "aʊ": ("AW",),
    "ɔɪ": ("OY",),
    "oʊ": ("OW",),
    "əʊ": ("OW",),
    "ɪə": ("IH", "R"),
    "ɛə": ("EH", "R"),
    "ʊə": ("UH", "R"),
    "tʃ": ("CH",),
    "dʒ": ("JH",),
    "ɜː": ("ER",),
    "iː": ("IY",),
    "uː": ("UW",),
    "ɑː": ("AA",),
    "ɔː": ("AO",),
    "ɚ": ("ER",),
    "ɝ": ("ER",),
    # vowels
    "i": ("IY",),
    "ɪ": ("IH",),
    "ᵻ": ("IH",),
    "e": ("EH",),
    "ɛ": ("EH",),
    "æ": ("AE",),
    "a": ("AE",),
    "ɐ": ("AH",),
    "ʌ": ("AH",),
    "ə": ("AH",),
    "ɑ": ("AA",),
    "ɒ": ("AA",),
    "ɔ": ("AO",),
    "o": ("OW",),
    "ʊ": ("UH",),
    "u": ("UW",),
    "ɜ": ("ER",),
    # consonants
    "p": ("P",),
    "b": ("B",),
    "t": ("T",),
    "d": ("D",),
    "ɾ": ("T",),
    "ʔ": ("T",),
    "k": ("K",),
    "ɡ": ("G",),
    "g": ("G",),
    "f": ("F",),
    "v": ("V",),
    "θ": ("TH",),
    "ð": ("DH",),
    "s": ("S",),
    "z": ("Z",),
    "ʃ": ("SH",),
    "ʒ": ("ZH",),
    "h": ("HH",),
    "x": ("HH",),
    "m": ("M",),
    "n": ("N",),
    "ŋ": ("NG",),
    "l": ("L",),
    "ɫ": ("L",),
    "ɹ": ("R",),
    "r": ("R",),
    "w": ("W",),
    "j": ("Y",),
}
_SYMBOLS = sorted(_IPA, key=len, reverse=True)
_IGNORED = set("ˈˌː.ˑ‿- \u0329\u0361\u032f")


def ipa_to_arpabet(ipa: str) -> list[str]:
    """Map an IPA string (stress and length marks allowed) to ARPAbet phones.

    Raises :class:`SpeechError` on a symbol it cannot map (naming it), never guesses silently.
    """
    phones: list[str] = []
    i = 0
    s = ipa.strip()
    while i < len(s):
        ch = s[i]
        if ch in _IGNORED:
            i += 1
            continue
        for sym in _SYMBOLS:
            if s.startswith(sym, i):
                # A length mark right after a short vowel does not change the phone.
                phones.extend(_IPA[sym])
                i += len(sym)
                break
        else:
            raise SpeechError(f"cannot map IPA symbol {ch!r} (U+{ord(ch):04X}) in {ipa!r}")
    # ARPAbet writes syllabic l/n after a schwa; collapse doubled phones from ties.
    out: list[str] = []
    for p in phones:
        if out and out[-1] == p and p not in ("AH",):
            continue
        if out and out[-1] == "ER" and p == "R":  # rhotic schwa before /r/: "ɚɹ"
            continue
        out.append(p)
    return out


@functools.lru_cache(maxsize=4096)
def espeak_ipa(word: str, voice: str = "en-us") -> str:
    """espeak-ng's IPA for ``word`` (cached)."""
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise SpeechError(
            "espeak-ng is needed to pronounce new words (run scripts/install-debian-packages.sh)"
        )
    proc = subprocess.run(
        [exe, "-q", "--ipa", "-v", voice, word], capture_output=True, text=True, check=False
    )
    if proc.returncode != 0:
        raise SpeechError(f"espeak-ng could not pronounce {word!r}: {proc.stderr.strip()}")
    return re.sub(r"\s+", " ", proc.stdout).strip()


def generate_pronunciation(word: str, voice: str = "en-us") -> list[str]:
    """ARPAbet phones for ``word`` (lower case letters, digits, apostrophes, hyphens)."""
    if not re.fullmatch(r"[a-z0-9'\-]+", word):
        raise SpeechError(f"cannot pronounce {word!r}: only letters, digits, ' and - are allowed")
    phones = ipa_to_arpabet(espeak_ipa(word, voice))
    if not phones:
        raise SpeechError(f"espeak-ng gave no phones for {word!r}")
    bad = [p for p in phones if p not in ARPABET]
    if bad:  # pragma: no cover - the table only produces ARPAbet
        raise SpeechError(f"pronunciation of {word!r} has unknown phones {bad}")
    return phones
