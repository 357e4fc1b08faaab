#!/usr/bin/env bash
# The main job on the paper's controller: check it, explain one decision,
# write its control surface and its fuzzylite export under out/.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out
cargo build -q --release -p fuzzy-targets --bin fuzzyc
fuzzyc=target/release/fuzzyc

echo "==> fuzzyc check examples/p3dx.fz"
$fuzzyc check examples/p3dx.fz
echo "==> fuzzyc eval examples/p3dx.fz --at e=50,de=25 --explain"
$fuzzyc eval examples/p3dx.fz --at e=50,de=25 --explain
echo "==> fuzzyc eval examples/p3dx.fz --grid 41 > out/p3dx-surface.csv"
$fuzzyc eval examples/p3dx.fz --grid 41 > out/p3dx-surface.csv
echo "==> fuzzyc build examples/p3dx.fz --target fll -o out"
$fuzzyc build examples/p3dx.fz --target fll -o out
