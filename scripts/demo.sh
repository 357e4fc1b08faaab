#!/usr/bin/env bash
# The main job on the paper's controller: check it, explain one decision,
# write its control surface and its fuzzylite export under out/.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out
cargo build -q --release -p fuzzyc --bin fuzzyc
fuzzyc=target/release/fuzzyc

echo "==> fuzzyc check examples/p3dx.fz"
$fuzzyc check examples/p3dx.fz
echo "==> fuzzyc eval examples/p3dx.fz --at e=50,de=25 --explain"
$fuzzyc eval examples/p3dx.fz --at e=50,de=25 --explain
echo "==> fuzzyc eval examples/p3dx.fz --grid 41 > out/p3dx-surface.csv"
$fuzzyc eval examples/p3dx.fz --grid 41 > out/p3dx-surface.csv
echo "==> fuzzyc build examples/p3dx.fz --target fll -o out"
$fuzzyc build examples/p3dx.fz --target fll -o out
echo "==> fuzzyc sim examples/p3dx-corrected.fz --path circle:0,0,1500 --start 2500,0,90 --out out/sim"
$fuzzyc sim examples/p3dx-corrected.fz --path circle:0,0,1500 --start 2500,0,90 --seconds 90 --out out/sim
echo "==> fuzzyc paper --out docs   (Figs. 7-10 of the paper and docs/paper.md)"
$fuzzyc paper --out docs
