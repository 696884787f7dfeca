#!/usr/bin/env bash
# Installs the Debian packages tourguide needs, when any is missing:
#   espeak-ng, sox   synthesize and process test speech (CI's audio tests)
#   libespeak-ng1    the speech synthesizer pyttsx3 drives
#   libportaudio2    the audio library sounddevice loads (microphone, playback)
#   sphinxtrain      bw + mllr_solve: acoustic-model adaptation (`tourguide adapt`)
#   sphinxbase-utils sphinx_fe: the adaptation's feature files
#   pocketsphinx     pocketsphinx_mdef_convert: the model's mdef as text for bw
# Runs apt-get only when something is missing, so a set-up machine pays nothing.
set -euo pipefail
packages=(espeak-ng sox libespeak-ng1 libportaudio2 sphinxtrain sphinxbase-utils pocketsphinx)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
