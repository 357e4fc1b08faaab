//! `fuzzyc operator`: the operator's console for a robot's radio link
//! (`fuzzy_runtime::operator`): STOP, START, a path and parameters out,
//! telemetry in, every frame logged.
//!
//! The session ([`Session`]) and the script ([`Script`]) are sans-IO, so a
//! test drives them with a simulated robot and clock exactly as [`run`]
//! drives them with a socket or serial port and the wall clock.

mod session;

use std::fmt;
use std::io::{self, IsTerminal, Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use clap::Args;
use fuzzy_runtime::host::{HostError, SERIAL_BAUDS, connect_tcp, open_serial};
use fuzzy_runtime::operator::Key;
use fuzzy_sim::spec::OwnedPathSpec;

pub use session::{Action, Script, Session, describe_telemetry, parse_script, sendable};

use crate::drive::DriveError;
use crate::failure::Failure;
use crate::values;

/// A key given on the command line: its `Debug` shows nothing of it.
#[derive(Clone)]
pub struct Secret(String);

impl fmt::Debug for Secret {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Secret(..)")
    }
}

fn secret(text: &str) -> Result<Secret, String> {
    // Checked in `run`, where the error can be worded without the text.
    Ok(Secret(text.to_owned()))
}

/// `fuzzyc operator`
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("link").required(true).args(["tcp", "serial"])))]
#[command(group(clap::ArgGroup::new("secret").required(true).args(["key", "key_file"])))]
#[command(
    after_help = "Every command is a frame with a SipHash-2-4 MAC under the key and a
sequence number above the last (the first is the Unix time in seconds,
and the console moves past the last number the robot reports); the robot
carries out only those, and honours STOP from any well-formed frame. The
key is 16 bytes as 32 hex digits; it is never sent, printed or logged.
Prefer --key-file: a --key is visible to other users in the process list.

Keys, on a terminal: space or s STOP, g START, p upload --path, + and -
the speed scale by 10 %, i PING, q quit. Ctrl-C sends STOP, then quits.

Script (--script, or standard input when it is not a terminal), commands
separated by `;` or new lines, `#` to the end of a line a comment:
  start | stop | ping            the command
  path [SPEC]                    upload SPEC (as --path), or --path
  place X,Y,HEADING              the robot is here now in the path's frame
                                 (mm, mm, degrees from the x-axis): SET_START
  speed F                        speed scale, 0 to 1 (0.5: half speed)
  telemetry MS                   telemetry period, 100 to 500 ms
  wait S                         wait S seconds (telemetry goes on)
The script ends after its last command; the exit code is 0, 2 for a bad
script or key, 3 when the link fails, 130 after Ctrl-C.

The log (--log) has one line per frame sent or received: seconds since the
start, tx or rx, type, sequence number, what it says, and its bytes.

Examples:
  fuzzyc operator --serial /dev/ttyUSB1 --baud 9600 --key-file robot.key --path circle:0,1500,1500
  fuzzyc operator --tcp 127.0.0.1:8102 --key-file robot.key --log op.log \\
      --script \"start; path circle:0,1500,1500; wait 5; stop; wait 2\"
  echo \"start; wait 10; stop\" | fuzzyc operator --tcp 127.0.0.1:8102 --key-file robot.key"
)]
pub struct OperatorArgs {
    /// The robot's radio link over TCP, `HOST:PORT`.
    #[arg(long, value_name = "HOST:PORT")]
    pub tcp: Option<String>,
    /// The radio modem on a serial port.
    #[arg(long, value_name = "DEV")]
    pub serial: Option<String>,
    /// Baud rate for `--serial` (50 to 4000000).
    #[arg(long, default_value_t = SERIAL_BAUDS[0], value_parser = clap::value_parser!(u32).range(50..=4_000_000))]
    pub baud: u32,
    /// The pre-shared key, 32 hex digits (visible in the process list: prefer --key-file).
    #[arg(long, value_name = "HEX", value_parser = secret)]
    pub key: Option<Secret>,
    /// A file holding the key as 32 hex digits (whitespace, `:` and `-` ignored).
    #[arg(long, value_name = "FILE")]
    pub key_file: Option<PathBuf>,
    /// The path the `p` key and `path` without SPEC upload: circle:XC,YC,R,
    /// ellipse:X1,Y1,X2,Y2,K, polyline:FILE.csv or arcs:FILE.csv (mm, the
    /// robot's odometry frame; at most 16 points).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true, value_parser = values::path)]
    pub path: Option<OwnedPathSpec>,
    /// Commands to run instead of keys (see below).
    #[arg(long, value_name = "COMMANDS")]
    pub script: Option<String>,
    /// Write every frame sent and received, with its time, to FILE.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// The first sequence number (default: the Unix time in seconds).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub seq: Option<u32>,
}

/// Reads the key from `--key` or `--key-file`; errors name the option and
/// never hold the key's text.
pub fn load_key(key: Option<&Secret>, key_file: Option<&PathBuf>) -> Result<Key, Failure> {
    match (key, key_file) {
        (Some(Secret(text)), _) => {
            Key::from_hex(text).map_err(|e| Failure::Usage(format!("--key: {e}")))
        }
        (None, Some(file)) => {
            let text = std::fs::read_to_string(file).map_err(|e| Failure::Io(file.clone(), e))?;
            Key::from_hex(&text)
                .map_err(|e| Failure::Usage(format!("--key-file {}: {e}", file.display())))
        }
        (None, None) => Err(Failure::Usage("give --key HEX or --key-file FILE".into())),
    }
}

trait Transport: Read + Write + Send {}
impl<T: Read + Write + Send> Transport for T {}

enum Input {
    Script(Script),
    /// Lines from standard input (not a terminal), parsed as they come.
    Lines(Script, Receiver<String>, u32, bool),
    /// Keys from a terminal in raw mode (restored when the guard drops).
    Keys(
        Receiver<u8>,
        #[allow(dead_code, reason = "held for its Drop")] Restore,
    ),
}

/// Runs `fuzzyc operator`.
pub fn run(args: &OperatorArgs) -> Result<ExitCode, Failure> {
    let key = load_key(args.key.as_ref(), args.key_file.as_ref())?;
    if let Some(p) = &args.path {
        sendable(p).map_err(|e| Failure::Usage(format!("--path: {e}")))?;
    }
    let mut input = match &args.script {
        Some(text) => Input::Script(Script::new(
            parse_script(text, "--script").map_err(Failure::Usage)?,
        )),
        None if !io::stdin().is_terminal() => {
            let (tx, rx) = mpsc::channel();
            std::thread::spawn(move || {
                for line in io::stdin().lines() {
                    let Ok(line) = line else { break };
                    if tx.send(line).is_err() {
                        break;
                    }
                }
            });
            Input::Lines(Script::default(), rx, 0, false)
        }
        None => {
            let (rx, restore) = raw_keys()?;
            Input::Keys(rx, restore)
        }
    };
    let mut log = match &args.log {
        Some(p) => Some(std::fs::File::create(p).map_err(|e| Failure::Io(p.clone(), e))?),
        None => None,
    };
    let first_seq = args.seq.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.as_secs().clamp(1, u64::from(u32::MAX / 2)) as u32)
    });
    let mut link: Box<dyn Transport> = match (&args.tcp, &args.serial) {
        (Some(addr), _) => Box::new(connect_tcp(addr.as_str()).map_err(|error| {
            Failure::Robot(DriveError::Open {
                target: addr.clone(),
                error,
                hint: "",
            })
        })?),
        (None, Some(dev)) => Box::new(open_serial(dev, args.baud).map_err(|e| {
            Failure::Robot(DriveError::Open {
                target: dev.clone(),
                error: e.into(),
                hint: "",
            })
        })?),
        (None, None) => {
            return Err(Failure::Usage(
                "give --tcp HOST:PORT or --serial DEV".into(),
            ));
        }
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        if let Err(e) = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst)) {
            eprintln!("warning: cannot catch Ctrl-C ({e}): it would quit without sending STOP");
        }
    }
    if matches!(input, Input::Keys(..)) {
        eprintln!("keys: space/s STOP, g START, p path, +/- speed, i ping, q quit");
    }
    let mut session = Session::new(key, first_seq, args.path.clone());
    let live = io::stderr().is_terminal();
    let start = Instant::now();
    let mut last_status = Instant::now() - Duration::from_secs(2);
    let mut buf = [0u8; 512];
    let result = loop {
        let now = start.elapsed().as_millis().min(u128::from(u32::MAX)) as u32;
        if stop.load(Ordering::SeqCst) {
            let r = send(&mut session, &mut *link, &Action::Stop, now);
            break r.map(|()| ExitCode::from(130));
        }
        let n = match link.read(&mut buf) {
            Ok(0) => break Err(lost(HostError::Disconnected)),
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                ) =>
            {
                0
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => 0,
            Err(e) => break Err(lost(HostError::Io(e))),
        };
        if n > 0 {
            session.receive(&buf[..n], now);
        } else {
            session.poll(now);
        }
        let (actions, done) = next_actions(&mut input, &mut session, now);
        let mut failed = None;
        let mut quit = done;
        for a in actions {
            if a == Action::Quit {
                quit = true;
                break;
            }
            if let Err(e) = send(&mut session, &mut *link, &a, now) {
                failed = Some(e);
                break;
            }
        }
        write_log(&mut log, &mut session, args)?;
        if let Some(e) = failed {
            break Err(e);
        }
        if quit {
            break Ok(ExitCode::SUCCESS);
        }
        if last_status.elapsed() >= Duration::from_millis(if live { 100 } else { 1000 }) {
            last_status = Instant::now();
            let mut err = io::stderr().lock();
            let _ = if live {
                write!(err, "\r{}\x1b[K", session.status(now))
            } else {
                writeln!(err, "{}", session.status(now))
            };
            let _ = err.flush();
        }
        if n == 0 && !matches!(input, Input::Keys(..)) {
            // The read timeout paces the loop; a serial port without data
            // may return at once.
            std::thread::sleep(Duration::from_millis(2));
        }
    };
    write_log(&mut log, &mut session, args)?;
    if live {
        eprintln!();
    }
    eprintln!("{}", session.summary());
    result
}

fn lost(e: HostError) -> Failure {
    Failure::Robot(DriveError::LinkLost(e))
}

fn send(
    session: &mut Session,
    link: &mut dyn Transport,
    action: &Action,
    now: u32,
) -> Result<(), Failure> {
    match session.frame(action, now) {
        Ok(Some(bytes)) => link
            .write_all(&bytes)
            .and_then(|()| link.flush())
            .map_err(|e| lost(HostError::Io(e))),
        Ok(None) => Ok(()),
        // A path the link cannot carry is the operator's to fix: said, not fatal.
        Err(e) => {
            eprintln!("\n{e}");
            Ok(())
        }
    }
}

/// The actions due now, and whether the input is finished.
fn next_actions(input: &mut Input, session: &mut Session, now: u32) -> (Vec<Action>, bool) {
    let mut out = Vec::new();
    match input {
        Input::Script(s) => {
            while let Some(a) = s.poll(now) {
                out.push(a);
            }
            (out, s.is_done())
        }
        Input::Lines(s, rx, line_no, eof) => {
            loop {
                match rx.try_recv() {
                    Ok(line) => {
                        *line_no += 1;
                        match parse_script(&line, &format!("standard input line {line_no}")) {
                            Ok(a) => s.extend(a),
                            Err(e) => eprintln!("\n{e}"),
                        }
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => {
                        *eof = true;
                        break;
                    }
                }
            }
            while let Some(a) = s.poll(now) {
                out.push(a);
            }
            (out, *eof && s.is_done())
        }
        Input::Keys(rx, _) => {
            while let Ok(k) = rx.try_recv() {
                let a = match k {
                    b' ' | b's' | b'S' => Action::Stop,
                    b'g' | b'G' => Action::Start,
                    b'p' | b'P' => Action::Path(None),
                    b'i' | b'I' => Action::Ping,
                    b'+' | b'=' => Action::Speed((session.speed_scale() + 100).min(1000)),
                    b'-' | b'_' => Action::Speed(session.speed_scale().saturating_sub(100)),
                    b'q' | b'Q' => Action::Quit,
                    _ => continue,
                };
                out.push(a);
            }
            (out, false)
        }
    }
}

fn write_log(
    log: &mut Option<std::fs::File>,
    session: &mut Session,
    args: &OperatorArgs,
) -> Result<(), Failure> {
    let lines = session.take_log();
    if let (Some(f), Some(p)) = (log.as_mut(), args.log.as_ref()) {
        for l in &lines {
            writeln!(f, "{l}").map_err(|e| Failure::Io(p.clone(), e))?;
        }
    }
    Ok(())
}

/// Puts the terminal in non-canonical mode without echo (Ctrl-C still
/// signals) until the guard is dropped, and reads keys on a thread.
fn raw_keys() -> Result<(Receiver<u8>, Restore), Failure> {
    use nix::sys::termios::{LocalFlags, SetArg, tcgetattr, tcsetattr};
    let stdin = io::stdin();
    let saved = tcgetattr(&stdin).map_err(|e| Failure::Usage(format!("standard input: {e}")))?;
    let mut raw = saved.clone();
    raw.local_flags
        .remove(LocalFlags::ICANON | LocalFlags::ECHO);
    tcsetattr(&stdin, SetArg::TCSANOW, &raw)
        .map_err(|e| Failure::Usage(format!("standard input: {e}")))?;
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut b = [0u8; 1];
        let mut stdin = io::stdin();
        while let Ok(1) = stdin.read(&mut b) {
            if tx.send(b[0]).is_err() {
                break;
            }
        }
    });
    Ok((rx, Restore(saved)))
}

/// The terminal's settings, put back when dropped.
struct Restore(nix::sys::termios::Termios);

impl Drop for Restore {
    fn drop(&mut self) {
        let _ =
            nix::sys::termios::tcsetattr(io::stdin(), nix::sys::termios::SetArg::TCSANOW, &self.0);
    }
}
