#!/usr/bin/env bash
# The programs some tests drive, from Debian's packages, installed where missing:
# chromium (test/test_report_page_browser.py: the report page in a real browser) and ffmpeg
# (analyze --animation run.mp4).  Needs root and apt-get (CI has both); elsewhere it says
# what to install and exits 1.  make test and make test-fast run it first.
# Usage: tools/install-test-tools.sh
set -euo pipefail
missing=()
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
command -v ffmpeg >/dev/null 2>&1 || missing+=(ffmpeg)
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null 2>&1; then
  echo "[test tools] missing: ${missing[*]} (Debian: sudo apt-get install ${missing[*]})" >&2
  exit 1
fi
echo "[test tools] apt-get install ${missing[*]}"
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
