#!/usr/bin/env bash
# IR Trainer: install what is missing, build the irsim program (Release; ./test.sh builds the
# rest), start the trainer.
# With a display: the trainer's window. Without one: a headless run that writes its pictures and
# report under out/ and prints what it did.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
irsim_setup irsim
BIN=build/app/irsim
if [[ -n "${DISPLAY:-}" || -n "${WAYLAND_DISPLAY:-}" ]]; then
  exec "$BIN" ui "$@"
else
  exec "$BIN" headless --out out "$@"
fi
