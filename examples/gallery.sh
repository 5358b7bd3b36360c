#!/usr/bin/env bash
# Every figure of the documentation's gallery into DIR (default figures/) and its page (DIR/gallery.md);
# the commands, one per figure, are listed on that page. Needs the [plot] extra (scripts/run.sh installs it).
set -euo pipefail
out=${1:-figures}
python "$(dirname "$0")/../scripts/gallery.py" --out "$out" --page "$out/gallery.md"
