//! The `fuzzyc` command as a user runs it: exit codes, output, messages.

mod support;

use std::process::{Command, Output};

fn fuzzyc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .env("NO_COLOR", "1")
        .output()
        .expect("run fuzzyc")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn check_accepts_the_paper() {
    let o = fuzzyc(&["check", "examples/p3dx.fz"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("controller `p3dx` is valid: 2 inputs, 2 outputs, 9 rules, 0 warnings")
    );
}

#[test]
fn check_reports_every_error_with_file_line_col_and_exits_1() {
    let o = fuzzyc(&["check", "fuzzy-dsl/tests/diagnostics/many_errors.fz"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    for at in [
        "many_errors.fz:3:14:",
        "many_errors.fz:3:81:",
        "many_errors.fz:6:69:",
        "many_errors.fz:10:20:",
        "many_errors.fz:12:9:",
    ] {
        assert!(err.contains(at), "missing {at} in\n{err}");
    }
    assert!(err.contains("error: the controller has 5 errors"), "{err}");
}

#[test]
fn check_exits_0_with_warnings_only() {
    let o = fuzzyc(&["check", "fuzzy-dsl/tests/diagnostics/unused_input.fz"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("2 warnings"), "{}", stderr(&o));
}

#[test]
fn eval_on_the_path_gives_the_m_singleton() {
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--at", "e=0,de=0"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o), "v_l = 200 mm/s\nv_r = 200 mm/s\n");
}

#[test]
fn eval_explain_names_the_rules_that_fired() {
    let o = fuzzyc(&[
        "eval",
        "examples/p3dx.fz",
        "--at",
        "e=75,de=-200",
        "--explain",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    // e = 75: Z = P = 0.5; de = -200: N = 1. (de=N, e=Z) = LH and (de=N, e=P) = LM fire at 0.5.
    assert!(
        out.contains("z = 0.5      if de is N and e is Z then v_l is L, v_r is H"),
        "{out}"
    );
    assert!(
        out.contains("z = 0.5      if de is N and e is P then v_l is L, v_r is M"),
        "{out}"
    );
    assert!(out.contains("v_l = 100 mm/s"), "{out}");
    assert!(out.contains("v_r = 250 mm/s"), "{out}");
}

#[test]
fn eval_grid_is_csv_over_the_ranges() {
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--grid", "5"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "e,de,v_l,v_r");
    assert_eq!(lines.len(), 1 + 25);
    assert!(lines.contains(&"0,0,200,200"));
    assert!(lines.contains(&"-1000,-500,300,100"));
}

#[test]
fn eval_rejects_bad_points_clearly() {
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--at", "e=1,x=2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no input is called `x` (inputs: e, de)"),
        "{}",
        stderr(&o)
    );
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--at", "e=1"]);
    assert!(
        stderr(&o).contains("no value for input de"),
        "{}",
        stderr(&o)
    );
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--at", "e=abc,de=0"]);
    assert!(
        stderr(&o).contains("`abc` is not a number"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    let o = fuzzyc(&["check", "no/such/file.fz"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/file.fz"), "{}", stderr(&o));
}

#[test]
fn build_fll_writes_a_file() {
    let dir = std::env::temp_dir().join(format!("fuzzyc-fll-{}", std::process::id()));
    let o = fuzzyc(&[
        "build",
        "examples/p3dx.fz",
        "--target",
        "fll",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("p3dx.fll")).expect("p3dx.fll written");
    assert!(text.contains("Engine: p3dx"), "{text}");
    assert!(text.contains("InputVariable: e"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn build_c_writes_header_and_source_with_the_bound() {
    let dir = std::env::temp_dir().join(format!("fuzzyc-c-{}", std::process::id()));
    let o = fuzzyc(&[
        "build",
        "examples/p3dx.fz",
        "--target",
        "c",
        "--strategy",
        "inline",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let h = std::fs::read_to_string(dir.join("p3dx.h")).expect("p3dx.h written");
    assert!(h.contains("p3dx_outputs p3dx_eval(p3dx_inputs in);"), "{h}");
    assert!(h.contains("exhaustive over every integer input"), "{h}");
    assert!(
        std::fs::read_to_string(dir.join("p3dx.c"))
            .unwrap()
            .contains("p3dx_eval(p3dx_inputs in)")
    );
    assert!(stderr(&o).contains("worst-case error"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_compares_both_strategies_with_the_tradeoff() {
    let o = fuzzyc(&["report", "examples/p3dx.fz", "--densities", "2,6"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("| inline | 0.500, 0.500 |"), "{out}");
    assert!(out.contains("| table |"), "{out}");
    assert!(out.contains("exhaustive over every integer input"), "{out}");
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("| 2 |") || l.starts_with("| 6 |"))
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
}

#[test]
fn build_rust_fixed_writes_documented_code() {
    let o = fuzzyc(&[
        "build",
        "examples/p3dx.fz",
        "--target",
        "rust-fixed",
        "--strategy",
        "table",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("pub fn eval(inputs: Inputs) -> Outputs"),
        "{out}"
    );
    assert!(
        !out.contains("if ") && !out.contains("match "),
        "branch in the fixed-point code:\n{out}"
    );
}

#[test]
fn p2os_decode_reads_hex_lines_and_flags_bad_checksums() {
    let dir = std::env::temp_dir().join(format!("fuzzyc-p2os-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("capture.txt");
    // P2OS.md's vectors: STOP, SETA -1000; then STOP with its low checksum byte wrong.
    std::fs::write(
        &file,
        "FA FB 03 1D 00 1D\nFA FB 06 05 1B E8 03 ED 1E  # SETA -1000\n\nFA FB 03 1D 00 1E\n",
    )
    .unwrap();
    let o = fuzzyc(&["p2os", "decode", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lines: Vec<String> = stdout(&o).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(
        lines[0].starts_with("STOP") && lines[0].contains("checksum ok"),
        "{lines:?}"
    );
    assert!(lines[1].contains("SETA -1000"), "{lines:?}");
    assert!(lines[2].contains("checksum BAD"), "{lines:?}");
    assert!(stderr(&o).contains("3 packets, 1 with a bad checksum"));
    // The same bytes as a raw capture, with garbage in front.
    let raw = dir.join("capture.bin");
    std::fs::write(&raw, [0x42, 0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D]).unwrap();
    let o = fuzzyc(&["p2os", "decode", "--raw", raw.to_str().unwrap()]);
    let out = stdout(&o);
    assert!(
        out.contains("(1 byte between packets skipped)") && out.contains("STOP"),
        "{out}"
    );
    // Not hex: a clear error with the line number.
    std::fs::write(&file, "FA FB\nZZ\n").unwrap();
    let o = fuzzyc(&["p2os", "decode", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("line 2"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn robot_refuses_bad_arguments_clearly() {
    let o = fuzzyc(&["robot", "--tcp", "127.0.0.1:0", "--room", "5000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--room") && stderr(&o).contains("expected 2 numbers"),
        "{}",
        stderr(&o)
    );
    let o = fuzzyc(&["robot", "--tcp", "not-an-address"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot listen on not-an-address"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn robot_serves_p2os_over_tcp() {
    use std::io::{Read, Write};
    let (mut child, addr) = support::spawn_robot(&[]);
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    let mut stream = loop {
        match std::net::TcpStream::connect(&addr) {
            Ok(s) => break s,
            Err(_) if std::time::Instant::now() < deadline => {
                std::thread::sleep(std::time::Duration::from_millis(50))
            }
            Err(e) => panic!("robot did not listen: {e}"),
        }
    };
    stream
        .set_read_timeout(Some(std::time::Duration::from_secs(3)))
        .unwrap();
    // SYNC0 is echoed (P2OS.md: FA FB 03 00 00 00).
    stream
        .write_all(&[0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00])
        .unwrap();
    let mut reply = [0u8; 6];
    stream.read_exact(&mut reply).unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(reply, [0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00]);
}

#[test]
fn robot_serves_p2os_on_a_pty() {
    use std::io::{BufRead, Read, Write};
    let mut child = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(["robot", "--pty"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // If the robot never answers, killing it ends the reads below with an error.
    let pid = child.id().to_string();
    std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(15));
        let _ = Command::new("kill").arg(&pid).status();
    });
    let mut line = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let path = line
        .split(" on ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .expect("device path printed")
        .to_string();
    let mut port = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(&path)
        .unwrap();
    // SYNC0 then SYNC1 are echoed (P2OS.md: FA FB 03 00 00 00, FA FB 03 01 00 01).
    port.write_all(&[0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00])
        .unwrap();
    let mut reply = [0u8; 6];
    port.read_exact(&mut reply).unwrap();
    port.write_all(&[0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01])
        .unwrap();
    let mut reply1 = [0u8; 6];
    port.read_exact(&mut reply1).unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(reply, [0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00]);
    assert_eq!(reply1, [0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01]);
}

#[test]
fn sim_follows_a_circle_and_writes_its_log_and_plot() {
    let out = std::env::temp_dir().join(format!("fuzzy-sim-{}", std::process::id()));
    let o = fuzzyc(&[
        "sim",
        "examples/p3dx-corrected.fz",
        "--path",
        "circle:0,0,1500",
        "--start",
        "2000,0,90",
        "--seconds",
        "60",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("settling time") && text.contains("RMS |e| settled"),
        "{text}"
    );
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    // 60 s at 10 Hz, plus the first step and the header.
    assert_eq!(csv.lines().count(), 602);
    assert!(csv.starts_with("t_s,x_mm,y_mm,"));
    let svg = std::fs::read_to_string(out.join("trajectory.svg")).unwrap();
    assert!(svg.contains("target path"));
    let _ = std::fs::remove_dir_all(&out);
}

/// The metric `label` (`RMS |e| settled`, …) of a `fuzzyc sim` summary, in mm.
fn metric_mm(text: &str, label: &str) -> f32 {
    text.lines()
        .find_map(|l| l.strip_prefix(label))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no `{label}` in {text}"))
}

/// Table 1 as printed on `circle:0,1500,1500` from (0, 0, 0°), 60 s, on
/// `--motion MODEL` with `extra` options: (settled, RMS |e| settled mm).
fn printed_table_on_the_circle(model: &str, extra: &[&str]) -> (bool, f32) {
    let out = std::env::temp_dir().join(format!("fuzzy-motion-{model}-{}", std::process::id()));
    let mut a = vec![
        "sim",
        "examples/p3dx.fz",
        "--path",
        "circle:0,1500,1500",
        "--start",
        "0,0,0",
        "--motion",
        model,
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(extra);
    let o = fuzzyc(&a);
    let _ = std::fs::remove_dir_all(&out);
    assert_eq!(o.status.code(), Some(0), "{a:?}: {}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("{model} motion")),
        "{}",
        stderr(&o)
    );
    let text = stdout(&o);
    (
        !text.contains("not settled"),
        metric_mm(&text, "RMS |e| settled"),
    )
}

/// The scenario of the motion-model issue. Measured: without noise the
/// printed table settles on both models, at a standing error of 74 mm
/// (RMS 73.9 mm on the simulator's model, 73.8 mm on the wheels'): the
/// simulator's separate ramps and whole °/s do not by themselves make it
/// diverge. With the pose noise of `--noise-seed 1` (5 mm, 0.5°) it never
/// settles on either (RMS 219 and 203 mm). A run counts as diverging when
/// the metrics module finds it never settles (e leaves a ±25 mm band
/// around its mean over the last quarter) and RMS |e| over that quarter
/// is above 150 mm, twice its settled figure. Nor does a late loop make it
/// diverge: with every command taking effect 100 ms after its pose (a SIP
/// cycle, `--latency 100`) it settles at the same standing error (RMS
/// 73.6 mm; 73.4 mm at 200 ms).
#[test]
fn the_printed_table_on_both_motion_models() {
    let diverges = |(settled, rms): (bool, f32)| !settled && rms > 150.0;
    let sim = printed_table_on_the_circle("simulator", &[]);
    let wheels = printed_table_on_the_circle("wheels", &[]);
    for (name, (settled, rms)) in [("simulator", sim), ("wheels", wheels)] {
        assert!(settled && (rms - 74.0).abs() < 2.0, "{name}: RMS {rms} mm");
    }
    let (settled, rms) = printed_table_on_the_circle("simulator", &["--latency", "100"]);
    assert!(
        settled && (rms - 74.0).abs() < 2.0,
        "100 ms late: RMS {rms} mm"
    );
    let sim = printed_table_on_the_circle("simulator", &["--noise-seed", "1"]);
    let wheels = printed_table_on_the_circle("wheels", &["--noise-seed", "1"]);
    assert!(diverges(sim), "simulator with noise: {sim:?}");
    assert!(diverges(wheels), "wheels with noise: {wheels:?}");
}

#[test]
fn motion_models_are_named_or_refused_by_clap() {
    for cmd in ["sim", "robot", "paper"] {
        let o = fuzzyc(&[cmd, "--help"]);
        assert!(stdout(&o).contains("--motion <MODEL>"), "{cmd}");
        assert!(stdout(&o).contains("simulator") && stdout(&o).contains("wheels"));
    }
    let o = fuzzyc(&["sim", "--help"]);
    assert!(stdout(&o).contains("[default: simulator]"));
    assert!(stdout(&o).contains("closer to a real P3-DX"));
    let o = fuzzyc(&["paper", "--help"]);
    assert!(stdout(&o).contains("[default: wheels]"));
    let o = fuzzyc(&[
        "sim",
        "examples/p3dx.fz",
        "--path",
        "circle:0,0,1000",
        "--motion",
        "tank",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("invalid value 'tank' for '--motion <MODEL>'")
            && err.contains("[possible values: simulator, wheels]"),
        "{err}"
    );
}

#[test]
fn sim_explains_bad_paths_and_numbers() {
    for (args, needle) in [
        (vec!["--path", "circle:0,0"], "expected 3 numbers"),
        (vec!["--path", "hexagon:1,2"], "unknown path kind `hexagon`"),
        (
            vec!["--path", "polyline:no/such.csv"],
            "cannot read `no/such.csv`",
        ),
        (
            vec!["--path", "circle:0,0,1000", "--start", "1,2,x"],
            "`x` is not a finite number",
        ),
        (
            vec!["--path", "circle:0,0,1000", "--seconds", "-3"],
            "expected a duration",
        ),
    ] {
        let mut a = vec!["sim", "examples/p3dx.fz"];
        a.extend(args);
        let o = fuzzyc(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        assert!(stderr(&o).contains(needle), "{a:?}: {}", stderr(&o));
    }
}

#[test]
fn plot_writes_memberships_and_surfaces_with_their_error() {
    let out = std::env::temp_dir().join(format!("fuzzy-plot-{}", std::process::id()));
    let o = fuzzyc(&[
        "plot",
        "examples/p3dx.fz",
        "--strategy",
        "inline",
        "--grid",
        "11",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in [
        "e-membership",
        "de-membership",
        "v_l-surface",
        "v_r-surface",
    ] {
        let svg = std::fs::read_to_string(out.join(format!("p3dx-{f}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{f}");
    }
    assert!(stdout(&o).contains("v_l: worst error of the inline fixed point on the 11×11 grid"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn failure_classes_have_their_own_exit_codes() {
    // A valid controller whose tolerance no table can meet: the compiler
    // refuses it (1), which is not a usage error (2).
    let dir = std::env::temp_dir().join(format!("fuzzy-cli-classes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/p3dx.fz"),
    )
    .unwrap()
    .replace("tolerance = 6.0;", "tolerance = 0.001;");
    let file = dir.join("tight.fz");
    std::fs::write(&file, src).unwrap();
    let o = fuzzyc(&[
        "build",
        file.to_str().unwrap(),
        "--target",
        "c",
        "--strategy",
        "table",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("tolerance"), "{}", stderr(&o));
    // A bad value is clap's usage error, naming the option.
    let o = fuzzyc(&["sim", "examples/p3dx.fz", "--path", "square:1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--path") && stderr(&o).contains("unknown path kind `square`"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("try '--help'"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs fuzzyc and fails the test if it takes longer than `limit` (a
/// hang, before the fixes of hostile input) instead of hanging the run.
fn fuzzyc_within(args: &[&str], limit: std::time::Duration) -> Output {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .env("NO_COLOR", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run fuzzyc");
    let deadline = std::time::Instant::now() + limit;
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            panic!("fuzzyc {args:?} did not finish within {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn sim_refuses_geometry_and_settings_beyond_f32_or_a_room_at_once() {
    // Before: the first three ran and then spun for ever in the plot's axis
    // code; NaN noise was taken and gave "RMS NaN" with exit 0.
    let out = std::env::temp_dir().join(format!("fuzzy-cli-hostile-sim-{}", std::process::id()));
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--path", "circle:0,0,1500", "--start", "1e20,0,90"],
            "`1e20` is out of range: coordinates and lengths are at most 1e6 mm",
        ),
        (
            vec!["--path", "circle:0,0,1e20"],
            "`1e20` is out of range: coordinates and lengths are at most 1e6 mm",
        ),
        (
            vec![
                "--path",
                "circle:0,0,1500",
                "--noise-seed",
                "1",
                "--noise-mm",
                "1e20",
            ],
            "expected a standard deviation in mm from 0 to 10000, got 1e20",
        ),
        (
            vec![
                "--path",
                "circle:0,0,1500",
                "--noise-seed",
                "1",
                "--noise-mm",
                "nan",
            ],
            "`nan` is not a finite number",
        ),
        (
            vec!["--path", "circle:0,0,1500", "--noise-deg", "NaN"],
            "`NaN` is not a finite number",
        ),
        (
            vec!["--path", "circle:0,0,1500", "--noise-mm", "-5"],
            "from 0 to 10000, got -5",
        ),
        (
            vec!["--path", "circle:0,0,1e300"],
            "`1e300` is out of range for f32: its magnitude must be below 3.4e38",
        ),
        (
            vec!["--path", "circle:0,0,1e-300"],
            "`1e-300` is too small for f32",
        ),
        (
            vec!["--path", "circle:0,0,0"],
            "the radius must be above zero, got 0",
        ),
        (
            vec!["--path", "circle:0,0,1500", "--rate-tau", "1e9"],
            "expected a time constant in seconds from 0 to 3600, got 1e9",
        ),
        (
            vec!["--path", "circle:0,0,1500", "--seconds", "1e300"],
            "out of range for f32",
        ),
    ] {
        let mut a = vec!["sim", "examples/p3dx.fz", "--out", out];
        a.extend(args);
        let o = fuzzyc_within(&a, std::time::Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{a:?}: {}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn numeric_options_of_every_command_are_range_checked() {
    let ms = std::time::Duration::from_secs(20);
    for (args, needle) in [
        // Before: 0 panicked in the table code, 4294967295 aborted on a
        // 68 GB allocation.
        (
            vec!["report", "examples/p3dx.fz", "--densities", "0"],
            "--densities",
        ),
        (
            vec!["report", "examples/p3dx.fz", "--densities", "4294967295"],
            "--densities",
        ),
        (
            vec!["report", "examples/p3dx.fz", "--densities", "65536"],
            "1..=65535",
        ),
        (
            vec![
                "drive",
                "examples/p3dx.fz",
                "--tcp",
                "127.0.0.1:1",
                "--path",
                "circle:1e20,0,1500",
            ],
            "`1e20` is out of range",
        ),
        (
            vec![
                "drive",
                "examples/p3dx.fz",
                "--tcp",
                "127.0.0.1:1",
                "--path",
                "circle:0,0,1500",
                "--dist-conv",
                "nan",
            ],
            "`nan` is not a finite number",
        ),
        (
            vec![
                "drive",
                "examples/p3dx.fz",
                "--serial",
                "/dev/null",
                "--path",
                "circle:0,0,1500",
                "--baud",
                "0",
            ],
            "--baud",
        ),
        (
            vec!["robot", "--tcp", "127.0.0.1:0", "--noise-mm-s", "nan"],
            "`nan` is not a finite number",
        ),
        (
            vec!["robot", "--tcp", "127.0.0.1:0", "--delay-ms", "4294967295"],
            "--delay-ms",
        ),
        (
            vec!["robot", "--tcp", "127.0.0.1:0", "--idle-timeout", "0"],
            "--idle-timeout",
        ),
        (
            vec!["robot", "--tcp", "127.0.0.1:0", "--room", "1e20,1000"],
            "at most 1000000 mm",
        ),
        (
            vec!["robot", "--tcp", "127.0.0.1:0", "--drop", "nan"],
            "`nan` is not a finite number",
        ),
        (
            vec!["robot", "--tcp", "127.0.0.1:0", "--start", "0,0,1e30"],
            "a heading is at most 360 degrees",
        ),
    ] {
        let o = fuzzyc_within(&args, ms);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    let many: Vec<String> = (1..=33).map(|d| d.to_string()).collect();
    let o = fuzzyc_within(
        &["report", "examples/p3dx.fz", "--densities", &many.join(",")],
        ms,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at most 32 densities, got 33"),
        "{}",
        stderr(&o)
    );
    // f64 overflow in `eval --at` is said as such.
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--at", "e=1e400,de=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`1e400` is out of range for f64"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_polyline_csv_with_a_byte_order_mark_keeps_its_first_point() {
    let dir = std::env::temp_dir().join(format!("fuzzy-cli-bom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("route.csv");
    std::fs::write(&csv, b"\xEF\xBB\xBF0,0\n1000,0\n1000,1000\n").unwrap();
    let path = format!("polyline:{}", csv.display());
    let out = dir.join("out");
    let a = [
        "sim",
        "examples/p3dx.fz",
        "--path",
        &path,
        "--seconds",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = fuzzyc(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Before: "open polyline of 2 points", the first one dropped.
    assert!(
        stderr(&o).contains("open polyline of 3 points"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("from (0, 0) mm"), "{}", stderr(&o));
    // A bad line says where.
    std::fs::write(&csv, "0,0\n1000,zero\n").unwrap();
    let o = fuzzyc(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("line 2, column 6: `zero` is not a finite number"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn p2os_decode_reads_hex_as_the_byte_stream_raw_does() {
    let dir = std::env::temp_dir().join(format!("fuzzy-p2os-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Before: 100,000 lines of `FA FB` were "100000 packets, 0 with a bad
    // checksum".
    let headers = dir.join("headers.txt");
    std::fs::write(&headers, "FA FB\n".repeat(100_000)).unwrap();
    let o = fuzzyc_within(
        &["p2os", "decode", headers.to_str().unwrap()],
        std::time::Duration::from_secs(30),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "0 packets, 0 with a bad checksum; 199998 bytes of junk skipped; 1 incomplete packet at the end"
        ),
        "{}",
        stderr(&o)
    );
    // Before: two packets on one line were refused; --raw decoded them.
    let hex = "FA FB 03 1D 00 1D FA FB 06 05 1B E8 03 ED 1E\n42 FA FB 03 1D 00  # cut\n1E\n";
    let file = dir.join("two.txt");
    std::fs::write(&file, hex).unwrap();
    let raw = dir.join("two.bin");
    let bytes: Vec<u8> = hex
        .lines()
        .flat_map(|l| fuzzy_runtime::p2os::parse_hex(l.split('#').next().unwrap()).unwrap())
        .collect();
    std::fs::write(&raw, &bytes).unwrap();
    let h = fuzzyc(&["p2os", "decode", file.to_str().unwrap()]);
    let r = fuzzyc(&["p2os", "decode", "--raw", raw.to_str().unwrap()]);
    assert_eq!(h.status.code(), Some(0), "{}", stderr(&h));
    let packets = |o: &Output| -> Vec<String> {
        stdout(o)
            .lines()
            .filter(|l| !l.starts_with('('))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(packets(&h), packets(&r));
    assert_eq!(stderr(&h), stderr(&r));
    let lines = packets(&h);
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(lines[0].starts_with("STOP") && lines[1].starts_with("SETA -1000"));
    assert!(lines[2].contains("checksum BAD"), "{lines:?}");
    assert!(
        stderr(&h).contains("3 packets, 1 with a bad checksum; 1 byte of junk skipped"),
        "{}",
        stderr(&h)
    );
    assert!(stdout(&h).contains("(1 byte between packets skipped, from line 2)"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sim_checks_out_before_it_runs() {
    let file = std::env::temp_dir().join(format!("fuzzy-cli-out-file-{}", std::process::id()));
    std::fs::write(&file, "not a directory").unwrap();
    let o = fuzzyc(&[
        "sim",
        "examples/p3dx.fz",
        "--path",
        "circle:0,0,1500",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("exists and is not a directory"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("simulating"), "{}", stderr(&o));
    let _ = std::fs::remove_file(&file);
}

#[test]
fn tune_writes_the_tuned_file_its_plot_and_a_table_and_refuses_files_without_tunables() {
    let out = std::env::temp_dir().join(format!("fuzzy-tune-{}", std::process::id()));
    let o = fuzzyc(&[
        "tune",
        "examples/p3dx-bias.fz",
        "--generations",
        "1",
        "--population",
        "4",
        "--seconds",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let tuned = std::fs::read_to_string(out.join("p3dx-bias-tuned.fz")).unwrap();
    // The file's own values are the first individual: one generation of
    // four cannot do worse, and the result is a valid controller.
    let t = fuzzy_dsl::tune::tunables(&tuned).unwrap();
    assert_eq!(t.len(), 6);
    assert!(fuzzy_dsl::compile(&tuned).controller.is_some());
    assert!(
        std::fs::read_to_string(out.join("cost.svg"))
            .unwrap()
            .contains("<svg")
    );
    let csv = std::fs::read_to_string(out.join("generations.csv")).unwrap();
    assert!(
        csv.starts_with("generation,best_mm,median_mm,ME,MD,VL,VM,VH,B\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let table = stdout(&o);
    assert!(table.contains("| circle 1 m, 0.5 m inside |"), "{table}");
    assert!(
        stderr(&o).contains("generation   1: best"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&out);
    let o = fuzzyc(&[
        "tune",
        "examples/p3dx-corrected.fz",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no tunable constant"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&out);
}
