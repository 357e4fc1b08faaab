"""Writes docs/benchmarks.md from the files scripts/bench.sh measured.

usage: report.py OUT_DIR CRITERION_DIR
"""
import json
import os
import re
import sys

OUT, CRIT = sys.argv[1], sys.argv[2]


def read(*p):
    with open(os.path.join(OUT, *p)) as f:
        return f.read()


def pairs(name):
    return [tuple(float(x) for x in l.split()) for l in read(name).splitlines() if l.strip()]


inputs = pairs("inputs.txt")
N = len(inputs)
ref = pairs("interpreter.out")


def err(outs):
    assert len(outs) == N, (len(outs), N)
    return max(abs(a - b) for o, r in zip(outs, ref) for a, b in zip(o, r))


def crit(group, name):
    with open(os.path.join(CRIT, group, name, "new", "estimates.json")) as f:
        return json.load(f)["mean"]["point_estimate"]


def bound(strategy):
    vals = re.findall(r"worst-case error ([0-9.]+)", read("bound-%s.txt" % strategy))
    return max(float(v) for v in vals)


versions = dict(l.split("=", 1) for l in read("versions.txt").splitlines())
b_inline, b_table = bound("inline"), bound("table")

# ---- host
host = {}
for name in ["interpreter", "rust_float", "rust_fixed_inline", "rust_fixed_table"]:
    host[name] = crit("p3dx", name) / N
for l in (read("host_c.txt") + read("fuzzylite.txt")).splitlines():
    k, v = l.split()
    host[k] = float(v)
errors = {"interpreter": 0.0, "fuzzylite": err(pairs("fuzzylite.out"))}
for k in ["rust_float", "rust_fixed_inline", "rust_fixed_table"]:
    errors[k] = err(pairs(k + ".out"))
for k in ["c_inline", "c_table", "c_float_by_hand"]:
    errors[k] = err(pairs(k + ".out"))
stated = {
    "rust_fixed_inline": b_inline,
    "c_inline": b_inline,
    "rust_fixed_table": b_table,
    "c_table": b_table,
}
labels = {
    "interpreter": "interpreter (`Controller::eval`, f64)",
    "rust_float": "`rust_float` (f32)",
    "rust_fixed_inline": "`rust_fixed` inline",
    "rust_fixed_table": "`rust_fixed` table",
    "c_inline": "generated C, inline (`cc -O2 -flto`)",
    "c_table": "generated C, table (`cc -O2 -flto`)",
    "c_float_by_hand": "hand-written float C (`cc -O2 -flto`)",
    "fuzzylite": "fuzzylite 6 `Engine::process()` (`c++ -O2`)",
}
fl = host["fuzzylite"]


def bound_cell(k):
    s = "%.3f" % errors[k]
    if k in stated:
        s += " (stated %.3f)" % stated[k]
    return s


# ---- AVR
def avr_run(text):
    cycles, out = [], []
    for l in text.splitlines():
        if l.startswith("cycles "):
            cycles.append(int(l.split()[1]))
        elif l.startswith("out "):
            out.append(int(l.split()[1]))
    words = [((out[i] | out[i + 1] << 8) ^ 0x8000) - 0x8000 for i in range(0, len(out), 2)]
    outs = [(float(words[i]), float(words[i + 1])) for i in range(0, len(words), 2)]
    empty, per = cycles[0], [c - cycles[0] for c in cycles[1:]]
    return per, outs


def avr_size(text):
    line = text.strip().splitlines()[-1].split()
    return int(line[0]), int(line[1]), int(line[2])


avr = {}
for s in ["inline", "table", "float_by_hand"]:
    per, outs = avr_run(read("avr", s, "run.txt"))
    t, d, b = avr_size(read("avr", s, "size-object.txt"))
    et, ed, eb = avr_size(read("avr", s, "size-elf.txt"))
    avr[s] = dict(min=min(per), max=max(per), err=err(outs), flash=t + d, ram=d + b, elf_flash=et + ed)

# The generated Rust (examples/firmware-avr/golden): the evaluator is
# p3dx_eval (the generated eval inlined into it) and the tables, module
# p3dx's statics, in .data (flash for their initial values, and RAM);
# binutils-avr leaves v0 names mangled, their path holding "4p3dx".
def rust_evaluator(text):
    code, tables = None, 0
    for l in text.splitlines():
        f = l.split()
        if len(f) != 4:
            continue
        size, kind, name = int(f[1], 16), f[2], f[3]
        if name == "p3dx_eval":
            code = size
        elif ("4p3dx" in name or "::p3dx::" in name) and kind in "dDbBrR":
            tables += size
    assert code is not None, "no p3dx_eval"
    return code, tables


for s in ["inline", "table"]:
    per, outs = avr_run(read("avr", "rust-" + s, "run.txt"))
    code, tables = rust_evaluator(read("avr", "rust-" + s, "nm.txt"))
    et, ed, eb = avr_size(read("avr", "rust-" + s, "size-elf.txt"))
    avr["rust_" + s] = dict(min=min(per), max=max(per), err=err(outs), flash=code + tables,
                            ram=tables, elf_flash=et + ed, same=outs == avr_run(read("avr", s, "run.txt"))[1])

# ---- Cortex-M
cm = {}
for cpu in ["cortex-m3", "cortex-m0"]:
    iv = [int(l.split()[1]) for l in read(cpu + ".plugin").splitlines() if l.startswith("interval ")]
    empty = iv[0]
    inl = [v - empty for v in iv[1 : 1 + N]]
    tab = [v - empty for v in iv[1 + N : 1 + 2 * N]]
    assert len(tab) == N, (cpu, len(iv))
    sizes = {}
    tables = 0
    for l in read(cpu + ".nm").splitlines():
        f = l.split()
        if len(f) != 4:
            continue
        size, name = int(f[1], 16), f[3]
        if name in ("fuzzy_eval_inline", "fuzzy_eval_table"):
            sizes[name] = size
        if "5table" in name and ("TABLE" in name or "SPLITS" in name):
            tables += size
    cm[cpu] = dict(
        inline=(min(inl), max(inl), sizes.get("fuzzy_eval_inline", 0)),
        table=(min(tab), max(tab), sizes.get("fuzzy_eval_table", 0), tables),
    )

exp = {s: crit("build", "expand_" + s) / 1e6 for s in ["inline", "table"]}

# ---- markdown
o = []
w = o.append
w("# Benchmarks of the paper's controller")
w("")
w("Written by `scripts/bench.sh` (every figure below measured in one run of it); do not edit by hand.")
w("Controller: `examples/p3dx.fz` (3×3, min AND, widths 150 mm and 100 mm/s, singletons 100/200/300 mm/s).")
w("Inputs: the %d pairs of `examples/firmware/golden/src/inputs.rs` (corners, breakpoints ±1, clamped values, seeded random), the same list for every figure." % N)
w("Error: the largest |output − interpreter| over those inputs and both outputs, in mm/s; for fixed point also the worst case the compiler states (exhaustive over every integer input).")
w("")
w("Machine: %s. Tools: %s; %s; %s; simavr %s; %s; fuzzylite %s." % (
    versions["machine"], versions["rustc"], versions["cc"],
    versions["avr_gcc"], versions["simavr"], versions["qemu"], versions["fuzzylite"]))
w("")
w("## Host: ns per evaluation (both outputs)")
w("")
w("| evaluator | ns/eval | fuzzylite ÷ this | error (mm/s) |")
w("|---|---:|---:|---|")
for k in ["interpreter", "rust_float", "rust_fixed_inline", "rust_fixed_table", "c_inline", "c_table", "c_float_by_hand", "fuzzylite"]:
    w("| %s | %.2f | %.1f× | %s |" % (labels[k], host[k], fl / host[k], bound_cell(k)))
w("")
w("Rust figures: criterion (`cargo bench --manifest-path tests/bench/Cargo.toml --bench eval`, " + versions["criterion"] + "), mean time of one pass over the list ÷ %d. C and C++ figures: best of 7 timed passes (`scripts/bench/host_c.c`, `scripts/bench/fuzzylite.cpp`)." % N)
w("")
w("## ATmega328P (simavr, 16 MHz): cycles per evaluation, flash and RAM")
w("")
w("| code | cycles min | cycles max | constant time | flash: code + tables (bytes) | RAM: data + bss (bytes) | whole test program flash | error (mm/s) |")
w("|---|---:|---:|---|---:|---:|---:|---|")
names = {"inline": "generated C, inline", "table": "generated C, table", "float_by_hand": "hand-written float C",
         "rust_inline": "generated Rust (`fuzzy!`), inline", "rust_table": "generated Rust (`fuzzy!`), table"}
stated_avr = {"inline": b_inline, "table": b_table, "rust_inline": b_inline, "rust_table": b_table}
for s in ["inline", "table", "rust_inline", "rust_table", "float_by_hand"]:
    a = avr[s]
    e = "%.3f" % a["err"] + (" (stated %.3f)" % stated_avr[s] if s in stated_avr else "")
    w("| %s | %d | %d | %s | %d | %d | %d | %s |" % (names[s], a["min"], a["max"], "yes" if a["min"] == a["max"] else "no", a["flash"], a["ram"], a["elf_flash"], e))
w("")
w("`avr-gcc -Os -mmcu=atmega328p`; the controller's object file measured by `avr-size` (text + data for flash, data + bss for RAM; tables live in flash via PROGMEM). Cycles: simavr's cycle counter between two marker writes around the call (`tests/avr/golden.c`, `tests/avr/harness.c`), minus an interval with the same data movement and no call; the call and return are included.")
w("")
w("The generated Rust: `examples/firmware-avr/golden`, `fuzzy!(file = \"examples/p3dx.fz\", strategy = …)` built by %s for `avr-none` with `-C target-cpu=atmega328p`, `opt-level = \"s\"`, LTO, under the same harness with the same marker protocol around a call of `p3dx_eval` (the generated `eval` inlined into it). Flash: that function's code and the tables' symbols (`avr-nm -S`); RAM: the tables, which Rust places in `.data` (no flash reads without assembly). Library routines it calls are not counted, as for the C. Its outputs equal the C's on every input: %s." % (
    versions.get("rustc_nightly", "nightly rustc"),
    "yes" if avr["rust_inline"]["same"] and avr["rust_table"]["same"] else "**no**"))
w("")
# The section tests/tests/avr_engines.rs writes (bench.sh runs it).
if os.path.exists(os.path.join(OUT, "avr-engines.md")):
    w(read("avr-engines.md").rstrip("\n"))
    w("")
w("## Cortex-M under qemu: instructions per evaluation, code and table bytes")
w("")
w("| core | strategy | instructions min | instructions max | code bytes | table bytes | error (mm/s) |")
w("|---|---|---:|---:|---:|---:|---|")
for cpu in ["cortex-m3", "cortex-m0"]:
    i = cm[cpu]["inline"]
    t = cm[cpu]["table"]
    w("| %s | inline | %d | %d | %d | 0 | %.3f (stated %.3f) |" % (cpu, i[0], i[1], i[2], errors["rust_fixed_inline"], b_inline))
    w("| %s | table | %d | %d | %d | %d | %.3f (stated %.3f) |" % (cpu, t[0], t[1], t[2], t[3], errors["rust_fixed_table"], b_table))
w("")
w("The generated Rust through `fuzzy!` (`examples/firmware/golden/src/count.rs`, `opt-level = \"s\"`, LTO), on qemu's lm3s6965evb and microbit machines; a TCG plugin (`scripts/bench/insn_count.c`) counts the instructions executed between the two marker functions around each call, minus an empty interval; call and return included. Code bytes: the size of the out-of-line function `fuzzy_eval_*` (the evaluator inlined into it); table bytes: the tables' symbols. The errors are those of the same Rust on the host (the golden tests check the emulated results are equal).")
w("")
w("## Build cost")
w("")
w("| `fuzzy!(file = \"examples/p3dx.fz\", strategy = …)` | expansion time |")
w("|---|---:|")
for s in ["inline", "table"]:
    w("| %s | %.0f ms |" % (s, exp[s]))
w("")
w("`fuzzy_targets::expand::expand` on the macro's tokens (criterion, release build): parse, check, lower, the exhaustive error bound over all %s integer inputs, and code generation." % "2,003,001")
w("")
w("## Targets")
w("")
w("| target | measured | met |")
w("|---|---|---|")
tb = avr["table"]
tgt = [
    ("ATmega328P table ≤ 250 cycles", "%d–%d cycles" % (tb["min"], tb["max"]), tb["max"] <= 250),
    ("ATmega328P table constant time", "min %d, max %d" % (tb["min"], tb["max"]), tb["min"] == tb["max"]),
    ("ATmega328P table ≤ 1 KiB flash (code + tables)", "%d bytes" % tb["flash"], tb["flash"] <= 1024),
    ("ATmega328P inline ≤ 1,000 cycles", "%d–%d cycles" % (avr["inline"]["min"], avr["inline"]["max"]), avr["inline"]["max"] <= 1000),
    ("ATmega328P inline constant time", "min %d, max %d" % (avr["inline"]["min"], avr["inline"]["max"]), avr["inline"]["min"] == avr["inline"]["max"]),
    ("generated Rust within 1.3× of C on the ATmega328P (cycles, both strategies)",
     "table %.2f× (%d vs %d), inline %.2f× (%d vs %d)" % (
         avr["rust_table"]["max"] / tb["max"], avr["rust_table"]["max"], tb["max"],
         avr["rust_inline"]["max"] / avr["inline"]["max"], avr["rust_inline"]["max"], avr["inline"]["max"]),
     avr["rust_table"]["max"] <= 1.3 * tb["max"] and avr["rust_inline"]["max"] <= 1.3 * avr["inline"]["max"]),
    ("generated Rust on the ATmega328P constant time",
     "table %d–%d, inline %d–%d" % (avr["rust_table"]["min"], avr["rust_table"]["max"],
                                    avr["rust_inline"]["min"], avr["rust_inline"]["max"]),
     avr["rust_table"]["min"] == avr["rust_table"]["max"] and avr["rust_inline"]["min"] == avr["rust_inline"]["max"]),
    ("Cortex-M0 table ≤ 60 instructions", "%d–%d instructions" % cm["cortex-m0"]["table"][:2], cm["cortex-m0"]["table"][1] <= 60),
    ("host `rust_fixed` table ≥ 100× faster than fuzzylite", "%.0f×" % (fl / host["rust_fixed_table"]), fl / host["rust_fixed_table"] >= 100),
    ("host `rust_float` ≤ hand-written float C", "%.2f ns vs %.2f ns" % (host["rust_float"], host["c_float_by_hand"]), host["rust_float"] <= host["c_float_by_hand"]),
]
for name, m, ok in tgt:
    w("| %s | %s | %s |" % (name, m, "yes" if ok else "**no**"))
print("\n".join(o))
