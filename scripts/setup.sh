#!/usr/bin/env bash
# Installs what synapse needs to build and test on a fresh Debian 12 machine:
# the z3 library and libclang (for the z3 bindings), tmux and neovim (REPL and editor
# tests), the ONNX Runtime library (from the PyPI onnxruntime wheel) and the Python
# test tools. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

need_apt=""
for pkg in libz3-dev libclang-dev tmux neovim; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need_apt="$need_apt $pkg"
done
if [ -n "$need_apt" ]; then
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $need_apt >/dev/null
fi

python3 -m pip install -q --disable-pip-version-check --root-user-action=ignore -r tests/requirements.txt

if command -v npm >/dev/null 2>&1 && [ -f editors/vscode/package-lock.json ]; then
    (cd editors/vscode && npm ci --silent --no-audit --no-fund >/dev/null)
fi
echo "setup done"
