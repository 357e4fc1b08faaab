#!/usr/bin/env bash
# Installs what the test suite needs on a fresh Debian machine, then runs it.
# Usage: scripts/test.sh            (from anywhere inside the repository)
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
command -v fuzzylite >/dev/null 2>&1 || need_apt+=(fuzzylite libfuzzylite-dev)
command -v cc >/dev/null 2>&1 || need_apt+=(gcc)
command -v avr-gcc >/dev/null 2>&1 || need_apt+=(gcc-avr avr-libc)
command -v qemu-system-arm >/dev/null 2>&1 || need_apt+=(qemu-system-arm)
command -v simavr >/dev/null 2>&1 || need_apt+=(simavr)
[ -f /usr/include/simavr/sim_avr.h ] || need_apt+=(libsimavr-dev)
# The ATmega1284P's and ATmega328P's start-up code, which the Rust AVR
# firmware and golden run link with.
[ -f /usr/lib/avr/lib/avr51/crtatmega1284p.o ] || need_apt+=(avr-libc)
[ -f /usr/lib/avr/lib/avr5/crtatmega328p.o ] || need_apt+=(avr-libc)
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "==> installing Debian packages: ${need_apt[*]}"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_apt[@]}"
fi

echo "==> rust targets ($SECONDS s)"
rustup target add thumbv6m-none-eabi thumbv7m-none-eabi thumbv7em-none-eabihf >/dev/null
# The AVR firmware (examples/firmware-avr, tests/tests/avr_rust.rs): nightly
# builds `core` from source for avr-none.
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
rustup component add rust-src clippy --toolchain nightly >/dev/null

echo "==> the compiler crates depend on no CLI, plotting, terminal, serial or robot crate ($SECONDS s)"
for p in fuzzy-dsl fuzzy-targets fuzzy-macros; do
  if cargo tree -q -p "$p" -e normal --prefix none \
       | grep -E '^(clap|plotters|nix|ctrlc|serialport|fuzzy-runtime|fuzzy-sim|fuzzyc) '; then
    echo "$p depends on the crates above: the compiler must not" >&2
    exit 1
  fi
done

echo "==> cargo nextest run ($SECONDS s)"
# nextest runs the tests of every binary side by side (cargo test runs the
# binaries one after another, and many of them wait on an emulator's real
# time); .config/nextest.toml says which tests must not compete for the
# cores and which start first.
command -v cargo-nextest >/dev/null 2>&1 || cargo install cargo-nextest --locked
cargo nextest run --workspace --all-features --profile ci 2>&1 | tee /tmp/fuzzy-test.log
echo "==> doctests (nextest does not run them) ($SECONDS s)"
cargo test --doc --workspace --all-features 2>&1 | tee -a /tmp/fuzzy-test.log
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null 2>&1 || cargo install cargo-fuzz --locked

# Each run: libFuzzer's closing statistics (runs, exec/s), or on a crash or
# a hang the end of its log (the input is in targets/fuzz/artifacts/).
fuzz() {
  local target=$1 log=/tmp/fuzzy-fuzz-$1.log
  shift
  # No AddressSanitizer: every fuzzed crate forbids `unsafe`, so it would
  # find nothing libFuzzer's own checks (panics, hangs, memory limit) miss,
  # and it slows the build and every run.
  if (cd targets && cargo +nightly fuzz run --sanitizer none "$target" -- -timeout=10 "$@") >"$log" 2>&1; then
    grep -E '^#[0-9]+[[:space:]]+DONE' "$log"
  else
    tail -n 40 "$log" >&2
    echo "fuzz target $target failed: $log" >&2
    exit 1
  fi
}
# One fuzz crate (targets/fuzz) holds every target: libFuzzer and the
# crates they share are built once.
echo "==> fuzzing the P2OS decoder for 10 s (cargo-fuzz, nightly) ($SECONDS s)"
fuzz decoder -max_total_time=10
echo "==> fuzzing the operator link's station and console for 10 s ($SECONDS s)"
fuzz operator -max_total_time=10
echo "==> fuzzing the front end and back ends for 15 s, seeded from examples/ and the hostile corpus ($SECONDS s)"
# cargo test wrote the hostile corpus to target/tmp/hostile/corpus; inputs
# over the target's 16 KiB are left out (the test covers them).
mkdir -p targets/fuzz/corpus/frontend targets/fuzz/corpus/path_spec
cp examples/*.fz fuzzy-dsl/tests/diagnostics/*.fz targets/fuzz/corpus/frontend/
find target/tmp/hostile/corpus -name '*.fz' -size -16k -exec cp {} targets/fuzz/corpus/frontend/ \;
fuzz frontend -max_total_time=15 -max_len=16384
echo "==> fuzzing the FLL, FIS and .fz readers for 20 s, seeded from fuzzylite's examples ($SECONDS s)"
# The installed examples are read where they are and copied only into the
# (uncommitted) corpus, each behind the byte that picks its format.
mkdir -p targets/fuzz/corpus/readers
for f in $(find /usr/share/doc/fuzzylite/examples -path '*/original' -prune -o \( -name '*.fll' -o -name '*.fis' \) -print); do
  case "$f" in *.fll) b='\000' ;; *.fis) b='\001' ;; esac
  { printf "$b"; cat "$f"; } > "targets/fuzz/corpus/readers/$(basename "$f")-$(printf '%s' "$f" | cksum | cut -d' ' -f1)"
done
for f in examples/*.fz; do { printf '\002'; cat "$f"; } > "targets/fuzz/corpus/readers/$(basename "$f")"; done
fuzz readers -max_total_time=20 -max_len=16385

echo "==> fuzzing --path, --start and the polyline reader for 10 s ($SECONDS s)"
cp targets/fuzz/seeds/path_spec/* targets/fuzz/corpus/path_spec/
fuzz path_spec -max_total_time=10

echo "==> no_std builds of the runtime ($SECONDS s)"
cargo build -q -p fuzzy-runtime --no-default-features --target thumbv6m-none-eabi
cargo build -q -p fuzzy-runtime --no-default-features --target thumbv7em-none-eabihf

echo "==> the AVR firmware: clippy (nightly, avr-none) ($SECONDS s)"
(cd examples/firmware-avr && rustup run nightly cargo clippy -q --release -- -D warnings)
(cd examples/firmware-avr && rustup run nightly cargo clippy -q --release -p fuzzy-golden-avr --all-features \
  --config 'build.rustflags=["-C","target-cpu=atmega328p"]' -- -D warnings)

echo "==> firmware with the paper's controller links with no panic path (thumbv6m, thumbv7em) ($SECONDS s)"
# Built in the firmware's target directory, which the emulator tests have
# filled: examples/nopanic states the same profile settings for the host
# crates as examples/firmware, so the host side of fuzzy! is compiled once
# for both.
export CARGO_TARGET_DIR=$PWD/examples/firmware/target
for t in thumbv6m-none-eabi thumbv7em-none-eabihf; do
  cargo build -q --release --manifest-path examples/nopanic/Cargo.toml --target "$t"
done
# The check itself must be able to fail: a deliberate panic path must not link.
if cargo build -q --release --manifest-path examples/nopanic/Cargo.toml --target thumbv6m-none-eabi \
     --features deliberate-panic 2>/tmp/fuzzy-nopanic.log; then
  echo "a deliberate panic path linked: the no-panic check is broken" >&2
  exit 1
fi
grep -q "undefined symbol: fuzzy_generated_code_can_panic" /tmp/fuzzy-nopanic.log
echo "no panic path in the generated code; the deliberate one fails the link as it must"
