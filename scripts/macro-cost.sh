#!/usr/bin/env bash
# What `fuzzy!` costs a crate outside the workspace on every rebuild.
#
# Creates fresh crates in a temporary directory (path dependencies on this
# checkout), builds each once, then touches src/main.rs and times the
# rebuild, in the default `dev` and `release` profiles (proc macros run
# unoptimised in both), for examples/p3dx.fz with `strategy = inline` and
# `strategy = table`, with the committed plan file examples/p3dx.plan next to
# the .fz and without it. The macro's share is the rebuild time minus the
# rebuild of the same crate without the macro call (same dependencies).
# Each time is the fastest of $RUNS rebuilds (default 3), wall-clock and
# CPU (user + system).
#
# It also builds and runs the two dependency variants: a crate whose only
# dependency is fuzzy-macros (calls `eval`), and one that also depends on
# fuzzy-runtime (uses `Fixed` as a `fuzzy_runtime::Controller`).
#
# Prints a markdown table on stdout. Not part of the test suite.
# Usage: scripts/macro-cost.sh [--keep]   (--keep leaves the temp dir)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
RUNS=${RUNS:-3}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/fuzzy-macro-cost.XXXXXX")
[ "${1:-}" = --keep ] || trap 'rm -rf "$WORK"' EXIT
# One target dir for every fixture: the dependencies are built once per profile.
export CARGO_TARGET_DIR=$WORK/target
unset RUSTFLAGS CARGO_BUILD_RUSTFLAGS CARGO_PROFILE_DEV_OPT_LEVEL CARGO_PROFILE_RELEASE_OPT_LEVEL

# fixture NAME DEPS MAIN: a crate in $WORK/NAME.
fixture() {
  local dir=$WORK/$1
  mkdir -p "$dir/src"
  cat >"$dir/Cargo.toml" <<EOF
[package]
name = "$1"
version = "0.1.0"
edition = "2024"
publish = false

[dependencies]
$2

[workspace]
EOF
  printf '%s\n' "$3" >"$dir/src/main.rs"
  cp "$ROOT/examples/p3dx.fz" "$dir/"
  # The same dependency versions as this checkout.
  cp "$ROOT/Cargo.lock" "$dir/"
}

MACROS="fuzzy-macros = { path = \"$ROOT/fuzzy-macros\" }"
RUNTIME="fuzzy-runtime = { path = \"$ROOT/runtime\" }"

main_with() { # strategy
  cat <<EOF
//! The paper's controller through \`fuzzy!\`, run through the runtime's trait.
use fuzzy_runtime::Controller as _;

fuzzy_macros::fuzzy!(file = "p3dx.fz", strategy = $1, module = p3dx);

fn main() {
    let out = p3dx::Fixed.eval([120, -30]);
    println!("{out:?}");
}
EOF
}

MAIN_EMPTY='//! The same dependencies, no macro call.
fn main() {
    println!("{:?}", fuzzy_runtime::p2os::Command::Pulse);
}'

MAIN_ONLY='//! Only fuzzy-macros: the plain evaluator.
fuzzy_macros::fuzzy!(file = "p3dx.fz", strategy = table);

fn main() {
    let out = p3dx::eval(p3dx::Inputs { e: 120, de: -30 });
    println!("{out:?}");
}'

fixture cost "$MACROS
$RUNTIME" "$(main_with inline)"
fixture empty "$MACROS
$RUNTIME" "$MAIN_EMPTY"
fixture only-macros "$MACROS" "$MAIN_ONLY"
fixture with-runtime "$MACROS
$RUNTIME" "$(main_with table)"

# build DIR PROFILE-FLAG: a build, its output shown only on failure.
build() {
  (cd "$1" && cargo build $2 --quiet 2>"$WORK/log") || { cat "$WORK/log" >&2; exit 1; }
}

# rebuild DIR PROFILE-FLAG: "WALL CPU", the fastest of $RUNS rebuilds after a
# touch, in seconds: wall-clock, and user + system time of cargo and rustc
# (less sensitive to other load on the machine).
rebuild() {
  local wall= cpu=
  for _ in $(seq "$RUNS"); do
    touch "$1/src/main.rs"
    local t
    t=$( { TIMEFORMAT='%R %U %S'; time build "$1" "$2"; } 2>&1 >/dev/null | tail -1)
    read -r w u s <<<"$t"
    wall=$(awk -v d="$w" -v best="$wall" 'BEGIN { if (best == "" || d < best) best = d; printf "%.2f", best }')
    cpu=$(awk -v d="$(awk -v u="$u" -v s="$s" 'BEGIN { print u + s }')" -v best="$cpu" \
      'BEGIN { if (best == "" || d < best) best = d; printf "%.2f", best }')
  done
  echo "$wall $cpu"
}

HAVE_PLAN=no
[ -f "$ROOT/examples/p3dx.plan" ] && HAVE_PLAN=yes

echo "==> dependency variants" >&2
for v in only-macros with-runtime; do
  if (cd "$WORK/$v" && cargo build --quiet 2>"$WORK/log-$v"); then
    echo "$v: builds, prints $("$CARGO_TARGET_DIR/debug/$v")" >&2
  else
    echo "$v: FAILS to build:" >&2
    grep -m3 '^error' "$WORK/log-$v" >&2 || true
  fi
done

echo "| profile | strategy | plan file | rebuild wall (s) | rebuild CPU (s) | without the macro: wall / CPU (s) | macro's share: wall / CPU (s) |"
echo "|---|---|---|---:|---:|---:|---:|"
for profile in dev release; do
  flag=
  [ $profile = release ] && flag=--release
  echo "==> $profile: first builds" >&2
  build "$WORK/empty" "$flag"
  read -r bw bc <<<"$(rebuild "$WORK/empty" "$flag")"
  for strategy in inline table; do
    main_with $strategy >"$WORK/cost/src/main.rs"
    plans=no
    [ $HAVE_PLAN = yes ] && plans="no yes"
    for plan in $plans; do
      rm -f "$WORK/cost/p3dx.plan"
      [ "$plan" = yes ] && cp "$ROOT/examples/p3dx.plan" "$WORK/cost/"
      echo "==> $profile $strategy, plan file: $plan" >&2
      build "$WORK/cost" "$flag"
      read -r w c <<<"$(rebuild "$WORK/cost" "$flag")"
      sw=$(awk -v t="$w" -v b="$bw" 'BEGIN { printf "%.2f", t - b }')
      sc=$(awk -v t="$c" -v b="$bc" 'BEGIN { printf "%.2f", t - b }')
      echo "| $profile | $strategy | $plan | $w | $c | $bw / $bc | $sw / $sc |"
    done
  done
done
