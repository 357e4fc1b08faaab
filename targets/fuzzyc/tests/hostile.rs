//! The hostile corpus (see `hostile/corpus.rs`) through every subcommand
//! that reads a `.fz`: each run must end within 20 s with exit code 0, 1
//! or 2, never a panic or a signal, and with a message on stderr when it
//! fails; every `build` that succeeds must give C that compiles with
//! `cc -std=c99 -Wall -Wextra -Werror -pedantic` and Rust that compiles
//! with `-D warnings` under `#![no_std]`.
//!
//! Every failure is collected and reported in one message. The generated
//! inputs are left in `target/tmp/hostile/corpus/` (where the fuzzing
//! script takes its seeds).

#[path = "hostile/corpus.rs"]
mod corpus;

use std::io::Read;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use corpus::Case;

/// The longest a run may take: twice the heaviest (`report` on a domain of
/// 2²⁴ points, an exhaustive inline bound and five sampled table rows,
/// about 10 s in the test profile with the other thread busy).
const TIMEOUT: Duration = Duration::from_secs(20);
/// Address-space limit of each run, KiB: a runaway allocation aborts
/// (and is reported) instead of exhausting a shared machine.
const MEMORY_KIB: u64 = 3 << 20;
/// Parallel runs.
const THREADS: usize = 2;
/// Generated files compiled by one `cc` or `rustc`.
const BATCH: usize = 40;
/// Bytes of stderr kept for the report.
const KEEP: usize = 64 << 10;

/// A `fuzzyc` command line of a case; `{}` stands for the file.
struct Run {
    args: Vec<String>,
    /// The kind of code it writes into its `-o` directory, if it builds.
    code: Option<Lang>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Lang {
    C,
    Rust,
}

fn runs(case: &Case) -> Vec<Run> {
    let mut v = Vec::new();
    let mut add = |a: &[&str], code: Option<Lang>| {
        v.push(Run {
            args: a.iter().map(|s| (*s).to_string()).collect(),
            code,
        })
    };
    add(&["check", "{}"], None);
    add(&["build", "{}", "--target", "fll"], None);
    add(&["build", "{}", "--target", "rust-float"], Some(Lang::Rust));
    for s in ["inline", "table"] {
        add(
            &["build", "{}", "--target", "c", "--strategy", s],
            Some(Lang::C),
        );
        add(
            &["build", "{}", "--target", "rust-fixed", "--strategy", s],
            Some(Lang::Rust),
        );
    }
    add(&["report", "{}"], None);
    for e in &case.extra {
        v.push(Run {
            args: e.clone(),
            code: None,
        });
    }
    v
}

struct Outcome {
    code: Option<i32>,
    signal: Option<i32>,
    timed_out: bool,
    stderr: String,
    elapsed: Duration,
}

/// Reads `r` to its end, keeping the first and the last KEEP / 2 bytes.
fn drain(mut r: impl Read + Send + 'static) -> thread::JoinHandle<Vec<u8>> {
    thread::spawn(move || {
        let (mut head, mut tail) = (Vec::new(), std::collections::VecDeque::<u8>::new());
        let mut cut = false;
        let mut buf = [0u8; 8192];
        while let Ok(n) = r.read(&mut buf) {
            if n == 0 {
                break;
            }
            let room = (KEEP / 2).saturating_sub(head.len());
            head.extend_from_slice(&buf[..n.min(room)]);
            tail.extend(&buf[n.min(room)..n]);
            while tail.len() > KEEP / 2 {
                tail.pop_front();
                cut = true;
            }
        }
        if cut {
            head.extend_from_slice(b"\n[...]\n");
        }
        head.extend(tail);
        head
    })
}

/// Runs `fuzzyc args` with the timeout and the memory limit.
fn fuzzyc(args: &[String]) -> Outcome {
    let start = Instant::now();
    let mut child: Child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
        .env("NO_COLOR", "1")
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fuzzyc");
    let out = drain(child.stdout.take().expect("stdout"));
    let err = drain(child.stderr.take().expect("stderr"));
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("poll fuzzyc") {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("reap fuzzyc");
        }
        thread::sleep(Duration::from_millis(5));
    };
    let elapsed = start.elapsed();
    let _ = out.join();
    let stderr = String::from_utf8_lossy(&err.join().unwrap_or_default()).into_owned();
    Outcome {
        code: status.code(),
        signal: status.signal(),
        timed_out,
        stderr,
        elapsed,
    }
}

/// The last lines of `s` that say something, on one line.
fn tail(s: &str, n: usize) -> String {
    let lines: Vec<&str> = s
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with('│') && !l.starts_with('─') && !l.starts_with('╭')
        })
        .collect();
    let t = lines[lines.len().saturating_sub(n)..].join(" | ");
    let cut: String = t.chars().take(240).collect();
    if cut.len() < t.len() {
        format!("{cut} …")
    } else {
        cut
    }
}

/// What is wrong with an outcome, if anything.
fn verdict(o: &Outcome) -> Option<String> {
    if o.timed_out {
        return Some(format!(
            "still running after {} s (killed)",
            TIMEOUT.as_secs()
        ));
    }
    if let Some(at) = o.stderr.find("panicked") {
        let from = o.stderr[..at].rfind('\n').map_or(0, |k| k + 1);
        let msg: Vec<&str> = o.stderr[from..].lines().take(2).collect();
        return Some(format!("panic: {}", tail(&msg.join("\n"), 2)));
    }
    if let Some(sig) = o.signal {
        return Some(format!(
            "killed by signal {sig}{}: {}",
            match sig {
                6 => " (abort)",
                11 => " (segfault)",
                9 => " (kill)",
                _ => "",
            },
            tail(&o.stderr, 1)
        ));
    }
    match o.code {
        Some(0) => None,
        Some(1 | 2) if o.stderr.trim().is_empty() => Some(format!(
            "exit {} with nothing on stderr",
            o.code.unwrap_or(-1)
        )),
        Some(1 | 2) => None,
        c => Some(format!("exit {c:?}: {}", tail(&o.stderr, 2))),
    }
}

/// Generated code to compile, from one successful build.
struct Built {
    what: String,
    lang: Lang,
    file: PathBuf,
}

#[derive(Default)]
struct Report {
    failures: Vec<String>,
    runs: usize,
    built: Vec<Built>,
    slowest: Vec<(Duration, String)>,
    /// Cases `check` accepts whose `build` with the declared strategy
    /// refuses: for its tolerance or its work, reported; for the
    /// controller's shape (overflow, unsupported, out of range), failed.
    disagree: Vec<String>,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("hostile")
}

fn run_case(case: &Case, report: &Mutex<Report>) {
    let dir = root();
    let file = dir.join("corpus").join(format!("{}.fz", case.name));
    std::fs::write(&file, &case.source).expect("write the case");
    let out = dir.join("out").join(&case.name);
    let _ = std::fs::remove_dir_all(&out);
    let mut check_ok = false;
    for (k, run) in runs(case).iter().enumerate() {
        let mut args: Vec<String> = run
            .args
            .iter()
            .map(|a| {
                if a == "{}" {
                    file.display().to_string()
                } else {
                    a.clone()
                }
            })
            .collect();
        let odir = out.join(k.to_string());
        if run.code.is_some() {
            args.push("-o".into());
            args.push(odir.display().to_string());
        }
        let o = fuzzyc(&args);
        if k == 0 {
            check_ok = o.code == Some(0);
        }
        let declared = if String::from_utf8_lossy(&case.source).contains("strategy = table") {
            "table"
        } else {
            "inline"
        };
        if check_ok
            && o.code == Some(1)
            && run.args[0] == "build"
            && run.args.last().is_some_and(|s| s == declared)
        {
            let why = o
                .stderr
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("");
            let line = format!(
                "{}: `fuzzyc {}`: {}",
                case.name,
                run.args
                    .join(" ")
                    .replace("{}", &format!("{}.fz", case.name)),
                why.trim().chars().take(160).collect::<String>()
            );
            // A tolerance or a work refusal depends on measuring; any other
            // is about the controller's shape, which `check` must give.
            let structural = [
                "cannot prove overflow-free",
                "unsupported:",
                "out of range:",
            ]
            .iter()
            .any(|w| o.stderr.contains(w));
            let mut r = report.lock().unwrap();
            if structural {
                r.failures.push(format!(
                    "{line} (check accepted it: the check pass must refuse or warn of this)"
                ));
            }
            r.disagree.push(line);
        }
        let shown = format!(
            "fuzzyc {}",
            run.args
                .join(" ")
                .replace("{}", &format!("{}.fz", case.name))
        );
        let mut r = report.lock().unwrap();
        r.runs += 1;
        r.slowest
            .push((o.elapsed, format!("{}: {shown}", case.name)));
        if let Some(why) = verdict(&o) {
            r.failures.push(format!("{}: `{shown}`: {why}", case.name));
            if k == 0 && (o.code.is_none() || o.timed_out || why.starts_with("panic")) {
                r.failures.push(format!(
                    "{}: (the other runs skipped: every subcommand runs the front end that failed)",
                    case.name
                ));
                return;
            }
            continue;
        }
        if o.code == Some(0)
            && let Some(lang) = run.code
        {
            let want = if lang == Lang::C { "c" } else { "rs" };
            let files: Vec<PathBuf> = std::fs::read_dir(&odir)
                .map(|d| {
                    d.filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| p.extension().is_some_and(|x| x == want))
                        .collect()
                })
                .unwrap_or_default();
            if files.is_empty() {
                r.failures.push(format!(
                    "{}: `{shown}`: exit 0 but no .{want} file written",
                    case.name
                ));
            }
            for f in files {
                r.built.push(Built {
                    what: format!("{}: `{shown}`", case.name),
                    lang,
                    file: f,
                });
            }
        }
    }
}

/// The first error of a compiler's output, with its location, on one line.
fn first_error(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    let Some(k) = lines.iter().position(|l| l.contains("error")) else {
        return tail(s, 3);
    };
    let at = lines[k..]
        .iter()
        .find(|l| l.trim_start().starts_with("-->"))
        .map_or("", |l| l.trim());
    let t = format!("{} {at}", lines[k].trim());
    t.chars().take(240).collect()
}

fn cc(files: &[&Built], obj_dir: &Path) -> Result<(), String> {
    let mut cmd = Command::new("cc");
    cmd.args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]);
    if files.len() == 1 {
        cmd.arg("-c")
            .arg(&files[0].file)
            .arg("-o")
            .arg(obj_dir.join("one.o"));
    } else {
        cmd.arg("-fsyntax-only");
        cmd.args(files.iter().map(|b| &b.file));
    }
    let o = cmd.output().map_err(|e| format!("cannot run cc: {e}"))?;
    if o.status.success() {
        Ok(())
    } else {
        Err(first_error(&String::from_utf8_lossy(&o.stderr)))
    }
}

fn rustc(files: &[&Built], dir: &Path, tag: &str) -> Result<(), String> {
    let lib = dir.join(format!("{tag}.rs"));
    let mut src = String::from("#![no_std]\n");
    for (k, b) in files.iter().enumerate() {
        src += &format!("pub mod m{k} {{\n    include!({:?});\n}}\n", b.file);
    }
    std::fs::write(&lib, src).map_err(|e| e.to_string())?;
    let o = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args([
            "--edition",
            "2024",
            "--crate-type",
            "lib",
            "-D",
            "warnings",
            "--emit",
            "obj",
        ])
        .arg("--crate-name")
        .arg(tag)
        .arg("-o")
        .arg(dir.join(format!("{tag}.o")))
        .arg(&lib)
        .output()
        .map_err(|e| format!("cannot run rustc: {e}"))?;
    if o.status.success() {
        Ok(())
    } else {
        Err(first_error(&String::from_utf8_lossy(&o.stderr)))
    }
}

/// Compiles `files` as one batch; when the batch fails, each file alone,
/// so each failure is named. Returns the failures.
fn compile(lang: Lang, files: &[&Built], dir: &Path, tag: &str) -> Vec<String> {
    let one = |b: &[&Built], t: &str| match lang {
        Lang::C => cc(b, dir),
        Lang::Rust => rustc(b, dir, t),
    };
    if files.is_empty() || one(files, tag).is_ok() {
        return Vec::new();
    }
    let mut fails = Vec::new();
    for (k, b) in files.iter().enumerate() {
        if let Err(e) = one(&[b], &format!("{tag}_{k}")) {
            let name = if lang == Lang::C { "C" } else { "Rust" };
            fails.push(format!("{}: {name} does not compile: {e}", b.what));
        }
    }
    fails
}

#[test]
fn hostile_corpus_exits_cleanly_and_builds_compile() {
    let start = Instant::now();
    let cases = corpus::all();
    let mut seen = std::collections::HashSet::new();
    for c in &cases {
        assert!(seen.insert(&c.name), "case name `{}` given twice", c.name);
    }
    assert!(cases.len() >= 150, "only {} cases", cases.len());
    let dir = root();
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("corpus")).unwrap();
    std::fs::create_dir_all(dir.join("compile")).unwrap();

    // Only some cases, if asked: HOSTILE_ONLY=substring.
    let only = std::env::var("HOSTILE_ONLY").ok();
    let chosen: Vec<&Case> = cases
        .iter()
        .filter(|c| only.as_deref().is_none_or(|o| c.name.contains(o)))
        .collect();
    let report = Mutex::new(Report::default());
    let next = AtomicUsize::new(0);
    thread::scope(|s| {
        for _ in 0..THREADS {
            s.spawn(|| {
                while let Some(c) = chosen.get(next.fetch_add(1, Ordering::Relaxed)) {
                    run_case(c, &report);
                }
            });
        }
    });
    let mut report = report.into_inner().unwrap();
    let run_time = start.elapsed();

    // Compile every successful build, in batches of BATCH files, on THREADS threads.
    let cdir = dir.join("compile");
    let mut counts = [0usize; 2];
    let mut jobs = Vec::new();
    for (li, lang) in [Lang::C, Lang::Rust].into_iter().enumerate() {
        let files: Vec<&Built> = report.built.iter().filter(|b| b.lang == lang).collect();
        counts[li] = files.len();
        for (k, chunk) in files.chunks(BATCH).enumerate() {
            jobs.push((lang, chunk.to_vec(), format!("batch_{li}_{k}")));
        }
    }
    let fails = Mutex::new(Vec::new());
    let next = AtomicUsize::new(0);
    thread::scope(|s| {
        for _ in 0..THREADS {
            s.spawn(|| {
                while let Some((lang, files, tag)) = jobs.get(next.fetch_add(1, Ordering::Relaxed))
                {
                    let f = compile(*lang, files, &cdir, tag);
                    fails.lock().unwrap().extend(f);
                }
            });
        }
    });
    let fails = fails.into_inner().unwrap();
    report.failures.extend(fails);
    report.slowest.sort_by_key(|t| std::cmp::Reverse(t.0));
    println!("slowest runs:");
    for (t, what) in report.slowest.iter().take(8) {
        println!("  {:6.2} s  {what}", t.as_secs_f64());
    }
    println!("slowest runs that ended by themselves:");
    for (t, what) in report.slowest.iter().filter(|(t, _)| *t < TIMEOUT).take(5) {
        println!("  {:6.2} s  {what}", t.as_secs_f64());
    }
    let ended: f64 = report
        .slowest
        .iter()
        .map(|(t, _)| t.as_secs_f64())
        .filter(|t| *t < TIMEOUT.as_secs_f64())
        .sum();
    println!(
        "runs took {:.1} s ({ended:.1} s of runs that ended by themselves, summed over threads), compiling {:.1} s",
        run_time.as_secs_f64(),
        (start.elapsed() - run_time).as_secs_f64()
    );
    report.disagree.sort();
    println!(
        "{} builds with the declared strategy refuse what check accepts:",
        report.disagree.len()
    );
    for d in &report.disagree {
        println!("  {d}");
    }
    assert!(
        report.failures.is_empty(),
        "hostile corpus: {} of {} runs or compilations failed ({} inputs):\n{}",
        report.failures.len(),
        report.runs + counts[0] + counts[1],
        chosen.len(),
        report.failures.join("\n")
    );
    println!(
        "hostile corpus: {} inputs, {} runs, all exit 0/1/2 with a message, {} builds compiled (C) / {} (Rust) in {:.1} s",
        chosen.len(),
        report.runs,
        counts[0],
        counts[1],
        start.elapsed().as_secs_f64()
    );
}
