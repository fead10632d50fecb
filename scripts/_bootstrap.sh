# Sourced by scripts/demo, scripts/test and scripts/build: make .venv from requirements.txt if missing or stale.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="${PYTHON:-python3.11}"
command -v "$PY" >/dev/null 2>&1 || PY=python3
if ! command -v "$PY" >/dev/null 2>&1; then
  echo "error: Python 3.11 is required; no python3.11 or python3 found on PATH" >&2; exit 2
fi
found="$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
if [ "$found" != "3.11" ]; then
  echo "error: Python 3.11 is required (bpy 5.0.1 ships cp311 wheels only); found $found at $(command -v "$PY")" >&2; exit 2
fi
stamp=".venv/.requirements.sha256"
want="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "==> bootstrapping .venv from requirements.txt (first run downloads bpy, ~400 MB)"
  "$PY" -m venv .venv
  .venv/bin/python -m pip install --quiet --upgrade pip
  .venv/bin/python -m pip install --quiet -r requirements.txt
  echo "$want" > "$stamp"
fi
export PATH="$ROOT/.venv/bin:$PATH"
VENV_PY="$ROOT/.venv/bin/python"
