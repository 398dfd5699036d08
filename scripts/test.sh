#!/usr/bin/env bash
# The project's test suite: formatting, lints, the Rust tests (unit, golden, CLI,
# property), the benches' compile step, and the editor and language-server tests.
set -euo pipefail
cd "$(dirname "$0")/.."

ORT_LIB="$(python3 - <<'PY' 2>/dev/null || true
import glob, os
try:
    import onnxruntime
    libs = sorted(glob.glob(os.path.join(os.path.dirname(onnxruntime.__file__), "capi", "libonnxruntime.so*")))
    print(libs[0] if libs else "")
except Exception:
    print("")
PY
)"
if [ -n "$ORT_LIB" ]; then export ORT_DYLIB_PATH="${ORT_DYLIB_PATH:-$ORT_LIB}"; fi

cargo fmt --all -- --check
cargo clippy --all-targets --quiet -- -D warnings
cargo build --quiet --bins
cargo test --quiet --lib --bins --tests --examples --no-fail-fast
cargo bench --no-run --quiet

if [ -d tests/lsp ] && ls tests/lsp/test_*.py >/dev/null 2>&1; then
    SYNAPSE_BIN="$PWD/target/debug/synapse" python3 -m pytest -q tests/lsp
fi
if [ -x editors/vim/test/run.sh ] && command -v nvim >/dev/null 2>&1; then
    editors/vim/test/run.sh
fi
if [ -d editors/vscode/node_modules ]; then
    (cd editors/vscode && npm test --silent)
fi
