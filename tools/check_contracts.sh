#!/usr/bin/env bash
# The contracts CI checks (issue 22, step 6), each configured in pyproject.toml:
#   1. imports: layers, no cycles, private modules (import-linter) and no other
#      package's underscore names (tools/check_private_imports.py);
#   2. ruff: the rule set, with docstring rules on the public API;
#   3. types: mypy over src/ddgkit;
#   4. doctests: every Examples section in src/ddgkit.
# Runs all four against the tree's own src/ (whatever is installed) and exits
# non-zero if any fails. Needs import-linter, ruff, mypy and pytest in the Python
# that ${PYTHON:-python} names.
# Run: tools/check_contracts.sh   (from anywhere inside the repository)
set -uo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python}"
export PYTHONPATH="src${PYTHONPATH:+:$PYTHONPATH}"

failed=()
check() {
    local name="$1"
    shift
    local t0=$SECONDS
    echo "== $name: $*"
    if "$@"; then
        echo "== $name: ok ($((SECONDS - t0)) s)"
    else
        echo "== $name: FAILED ($((SECONDS - t0)) s)"
        failed+=("$name")
    fi
}

lint_imports() {
    "$PY" -c 'import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())' \
        --no-cache
}

check imports lint_imports
check private-names "$PY" tools/check_private_imports.py
check ruff "$PY" -m ruff check .
check mypy "$PY" -m mypy
check doctests "$PY" -m pytest --doctest-modules src/ddgkit -q -p no:cacheprovider

if ((${#failed[@]})); then
    echo "contracts broken: ${failed[*]}"
    exit 1
fi
echo "all contracts kept"
