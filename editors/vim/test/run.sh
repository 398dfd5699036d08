#!/usr/bin/env bash
# Tests the Vim support with Neovim 0.7+: filetype detection, the ftplugin, syntax
# groups at chosen places and indentation (check.vim), attaching a language
# server to .syn buffers as README.md describes (check_lsp.lua, with a stand-in
# server in Python), and the real `synapse lsp` through Neovim's client
# (check_real_lsp.lua: $SYNAPSE_BIN, else the repository's target/debug/synapse;
# skipped with a message when neither exists). Prints each failure and a closing "N passed, N failed" line;
# exits non-zero on any mismatch.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
vim_dir="$(dirname "$here")"
nvim="${NVIM:-nvim}"

if ! command -v "$nvim" >/dev/null 2>&1; then
    echo "editors/vim/test/run.sh: $nvim not found (apt-get install neovim); cannot test" >&2
    exit 1
fi
if ! command -v python3 >/dev/null 2>&1; then
    echo "editors/vim/test/run.sh: python3 not found; the LSP attach test needs it" >&2
    exit 1
fi

scripts=(check.vim check_lsp.lua)
repo="$(cd "$vim_dir/../.." && pwd)"
export SYNAPSE_BIN="${SYNAPSE_BIN:-$repo/target/debug/synapse}"
if [ -x "$SYNAPSE_BIN" ]; then
    scripts+=(check_real_lsp.lua)
else
    echo "skipping check_real_lsp.lua: no synapse binary at $SYNAPSE_BIN (cargo build, or set SYNAPSE_BIN)"
fi

log="$(mktemp)"
trap 'rm -f "$log"' EXIT

total_passed=0
total_failed=0
# -u NONE -i NONE -n: no user config, shada or swap file can change the result; the
# runtime path puts editors/vim first so its ftdetect/ftplugin/syntax/indent/lua files
# are the ones used.
for script in "${scripts[@]}"; do
    : >"$log"
    status=0
    SYNAPSE_VIM_TEST_LOG="$log" timeout 60 "$nvim" --headless -u NONE -i NONE -n \
        --cmd "set runtimepath^=$vim_dir" \
        --cmd 'filetype plugin indent on' \
        --cmd 'syntax on' \
        -c "source $here/$script" </dev/null >/dev/null 2>&1 || status=$?
    counts="$(grep '^counts ' "$log" || true)"
    if [ -z "$counts" ]; then
        echo "FAIL $script: nvim exited with status $status before writing results"
        total_failed=$((total_failed + 1))
        continue
    fi
    grep -v '^counts ' "$log" | sed "s/^/$script: /" || true
    read -r _ passed failed <<<"$counts"
    if [ "$status" -ne 0 ] && [ "$failed" -eq 0 ]; then
        echo "FAIL $script: nvim exited with status $status"
        failed=1
    fi
    total_passed=$((total_passed + passed))
    total_failed=$((total_failed + failed))
done

echo "vim: $total_passed passed, $total_failed failed"
[ "$total_failed" -eq 0 ]
