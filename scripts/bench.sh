#!/usr/bin/env bash
# Benchmarks of the paper's controller (examples/p3dx.fz), every figure
# measured side by side in this one run, printed as a markdown table and
# written to docs/benchmarks.md:
#   host     ns per evaluation: interpreter, rust_float, rust_fixed inline and
#            table (criterion, the crate tests/bench, outside the main
#            workspace), the generated C, the hand-written float C and
#            fuzzylite 6's process() (C and C++ harnesses built here);
#   AVR      ATmega328P in simavr: cycles per evaluation (min/max over the
#            input list), flash and RAM (avr-size), per strategy, for C and
#            for the generated Rust (examples/firmware-avr/golden, nightly);
#            and three fuzzylite engines by the table strategy
#            (tests/tests/avr_engines.rs);
#   Cortex-M M3 and M0 under qemu: instructions per evaluation (a TCG plugin
#            counting between two marker symbols), code and table bytes;
#   build    the time to expand fuzzy! for the paper's controller, and, when
#            scripts/macro-cost.sh exists, its table of the macro's rebuild
#            cost.
# Every figure stands beside its error against the interpreter on the same
# inputs (measured) and, for fixed point, the bound the compiler states.
# Not part of the test suite: run it by hand. Usage: scripts/bench.sh [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
QUICK=${1:-}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
OUT=$CARGO_TARGET_DIR/fuzzy-bench
rm -rf "$OUT" && mkdir -p "$OUT"

need() { command -v "$1" >/dev/null 2>&1 || { echo "bench.sh: \`$1\` is missing: apt-get install $2" >&2; exit 1; }; }
need cc gcc; need c++ g++; need avr-gcc "gcc-avr avr-libc"; need avr-size binutils-avr
need qemu-system-arm qemu-system-arm; need nm binutils; need python3 python3
[ -f /usr/include/simavr/sim_avr.h ] || { echo "bench.sh: apt-get install libsimavr-dev" >&2; exit 1; }
[ -f /usr/include/fl/Headers.h ] || { echo "bench.sh: apt-get install libfuzzylite-dev" >&2; exit 1; }

echo "==> generated code and stated bounds" >&2
cargo build -q --release --bin fuzzyc
FUZZYC=$CARGO_TARGET_DIR/release/fuzzyc
for s in inline table; do
  "$FUZZYC" build --target c --strategy $s -o "$OUT/c-$s" examples/p3dx.fz 2>"$OUT/bound-$s.txt"
done
"$FUZZYC" build --target fll -o "$OUT/fll" examples/p3dx.fz 2>/dev/null

echo "==> lints of the benchmark crate (tests/bench)" >&2
cargo fmt --manifest-path tests/bench/Cargo.toml --check
cargo clippy -q --manifest-path tests/bench/Cargo.toml --all-targets -- -D warnings

echo "==> cargo bench (interpreter, rust_float, rust_fixed, fuzzy! expansion)" >&2
CRIT_ARGS=()
[ "$QUICK" = --quick ] && CRIT_ARGS=(--warm-up-time 1 --measurement-time 2)
# Criterion writes its estimates under $CARGO_TARGET_DIR/criterion; this
# run's are the only ones report.py may read.
rm -rf "$CARGO_TARGET_DIR/criterion"
FUZZY_BENCH_OUT=$OUT cargo bench -q --manifest-path tests/bench/Cargo.toml --bench eval -- "${CRIT_ARGS[@]}" \
  >"$OUT/criterion.log" 2>&1 || { cat "$OUT/criterion.log" >&2; exit 1; }

echo "==> host C and fuzzylite" >&2
H=$OUT/host && mkdir -p "$H"
cp "$OUT/c-table/p3dx.h" "$H/"
cc -O2 -flto -std=c99 -I"$H" -Dp3dx_eval=p3dx_eval_inline -c -o "$H/inline.o" "$OUT/c-inline/p3dx.c"
cc -O2 -flto -std=c99 -I"$H" -Dp3dx_eval=p3dx_eval_table -c -o "$H/table.o" "$OUT/c-table/p3dx.c"
cc -O2 -flto -std=c99 -I"$H" -Dp3dx_eval=p3dx_eval_float -c -o "$H/float.o" scripts/bench/p3dx_float.c
cc -O2 -flto -std=c99 -I"$H" -o "$H/host_c" scripts/bench/host_c.c "$H/inline.o" "$H/table.o" "$H/float.o"
"$H/host_c" "$OUT/inputs.txt" "$OUT" >"$OUT/host_c.txt"
c++ -O2 -std=c++11 -o "$H/fuzzylite" scripts/bench/fuzzylite.cpp -lfuzzylite
"$H/fuzzylite" "$OUT/fll/p3dx.fll" "$OUT/inputs.txt" "$OUT/fuzzylite.out" >"$OUT/fuzzylite.txt"

echo "==> ATmega328P in simavr" >&2
A=$OUT/avr && mkdir -p "$A"
cc -std=c99 -D_DEFAULT_SOURCE -O2 -o "$A/harness" tests/avr/harness.c -lsimavr
python3 - "$OUT/inputs.txt" >"$A/golden_inputs.h" <<'PY'
import sys
pairs = [l.split() for l in open(sys.argv[1]) if l.strip()]
lit = lambda v: "INT16_MIN" if int(v) == -32768 else v
print("#define GOLDEN_COUNT %d" % len(pairs))
print("static const int16_t GOLDEN_INPUTS[GOLDEN_COUNT][2] PROGMEM = {")
for e, d in pairs:
    print("    {%s, %s}," % (lit(e), lit(d)))
print("};")
PY
for s in inline table float_by_hand; do
  d=$A/$s && mkdir -p "$d"
  cp "$OUT/c-table/p3dx.h" "$d/"
  src=$OUT/c-$s/p3dx.c; [ $s = float_by_hand ] && src=scripts/bench/p3dx_float.c
  cp "$src" "$d/p3dx.c"
  avr-gcc -mmcu=atmega328p -Os -std=c99 -I"$d" -I"$A" -c -o "$d/p3dx.o" "$d/p3dx.c"
  avr-gcc -mmcu=atmega328p -Os -std=c99 -I"$d" -I"$A" -o "$d/golden.elf" tests/avr/golden.c "$d/p3dx.o"
  avr-size "$d/p3dx.o" >"$d/size-object.txt"
  avr-size "$d/golden.elf" >"$d/size-elf.txt"
  timeout 600 "$A/harness" "$d/golden.elf" >"$d/run.txt" 2>"$d/run.err"
done

echo "==> the generated Rust on the ATmega328P (examples/firmware-avr/golden, nightly)" >&2
# The same inputs (the golden list, compiled in), harness and marker
# protocol as the C; built for the ATmega328P after the workspace's
# ATmega1284P (the last -C target-cpu wins), in the firmware's own target
# directory.
(cd examples/firmware-avr && env -u CARGO_TARGET_DIR -u RUSTFLAGS -u CARGO_ENCODED_RUSTFLAGS \
  rustup run nightly cargo build -q --release -p fuzzy-golden-avr \
  --config 'build.rustflags=["-C","target-cpu=atmega328p"]')
for s in inline table; do
  d=$A/rust-$s && mkdir -p "$d"
  elf=examples/firmware-avr/target/avr-none/release/golden-$s.elf
  # The evaluator's symbols (report.py sums p3dx_eval and module p3dx's
  # statics).
  avr-nm -S "$elf" >"$d/nm.txt"
  avr-size "$elf" >"$d/size-elf.txt"
  timeout 600 "$A/harness" "$elf" >"$d/run.txt" 2>"$d/run.err"
done

echo "==> fuzzylite engines on the ATmega328P (tests/tests/avr_engines.rs)" >&2
FUZZY_BENCH_OUT=$OUT cargo test -q -p fuzzy-tests --test avr_engines -- --exact \
  fuzzylite_engines_on_the_atmega328p_equal_the_plan >"$OUT/avr-engines.log" 2>&1 \
  || { cat "$OUT/avr-engines.log" >&2; exit 1; }

echo "==> Cortex-M under qemu" >&2
(cd examples/firmware && env -u CARGO_TARGET_DIR cargo build -q --release --bin count \
  --target thumbv7m-none-eabi --target thumbv6m-none-eabi)
cc -shared -fPIC -O2 -o "$OUT/insn_count.so" scripts/bench/insn_count.c
for m in thumbv7m-none-eabi:lm3s6965evb:cortex-m3 thumbv6m-none-eabi:microbit:cortex-m0; do
  IFS=: read -r tg machine cpu <<<"$m"
  elf=examples/firmware/target/$tg/release/count
  start=$(nm "$elf" | awk '/ fuzzy_mark_start$/{print "0x"$1}')
  end=$(nm "$elf" | awk '/ fuzzy_mark_end$/{print "0x"$1}')
  timeout 300 qemu-system-arm -cpu $cpu -machine $machine -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native \
    -plugin "$OUT/insn_count.so,start=$start,end=$end" -d plugin -D "$OUT/$cpu.plugin" \
    -kernel "$elf" >"$OUT/$cpu.stdout" 2>/dev/null
  nm -S --size-sort "$elf" >"$OUT/$cpu.nm"
done

# ---- hook: the fuzzy! macro's rebuild cost. scripts/macro-cost.sh, when
# it exists, measures it and prints a markdown table; it goes into
# docs/benchmarks.md as its own section, measured in this run like the rest.
if [ -f scripts/macro-cost.sh ]; then
  echo "==> fuzzy! rebuild cost (scripts/macro-cost.sh)" >&2
  bash scripts/macro-cost.sh >"$OUT/macro-cost.md"
fi

echo "==> report" >&2
{
  echo "criterion=$([ "$QUICK" = --quick ] && echo 'quick (1 s warm-up, 2 s measurement)' || echo 'default (3 s warm-up, 5 s measurement)')"
  echo "machine=$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores"
  echo "rustc=$(rustc --version)"
  echo "cc=$(cc --version | head -1)"
  echo "avr_gcc=$(avr-gcc --version | head -1)"
  echo "rustc_nightly=$(rustup run nightly rustc --version)"
  echo "simavr=$(dpkg-query -W -f='${Version}' simavr 2>/dev/null || echo '?')"
  echo "qemu=$(qemu-system-arm --version | head -1)"
  echo "fuzzylite=$(dpkg-query -W -f='${Version}' libfuzzylite-dev 2>/dev/null || echo '?')"
} >"$OUT/versions.txt"
{
  python3 scripts/bench/report.py "$OUT" "$CARGO_TARGET_DIR/criterion"
  if [ -f "$OUT/macro-cost.md" ]; then
    echo
    echo "## Rebuild cost of \`fuzzy!\`"
    echo
    echo "Measured in the same run by \`scripts/macro-cost.sh\`."
    echo
    cat "$OUT/macro-cost.md"
  fi
  # The Rust follower on the AVR, measured by its closed-loop test
  # (tests/tests/avr_rust.rs), which this script does not rerun.
  if [ -f docs/avr-rust.md ]; then
    echo
    cat docs/avr-rust.md
  fi
} >"$OUT/benchmarks.md"
cp "$OUT/benchmarks.md" docs/benchmarks.md
cat docs/benchmarks.md
