#!/usr/bin/env bash
# mypy cannot follow setuptools' package-dir mapping, so lay the `stride` package out as it is
# installed (stride/{dsl,compiler,runtime} as symlinks) and check that tree.
set -euo pipefail
venv="$1"
root="$(pwd)"
tree=.typecheck/stride
rm -rf .typecheck && mkdir -p "$tree"
for f in stride/*.py; do ln -s "$root/$f" "$tree/$(basename "$f")"; done
ln -s "$root/dsl" "$tree/dsl"
ln -s "$root/compiler" "$tree/compiler"
ln -s "$root/runtime" "$tree/runtime"
cd .typecheck && "$root/$venv/bin/mypy" --config-file "$root/pyproject.toml" -p stride
