//! The session and the script, sans-IO: actions become frames, received
//! bytes become reports, and both become log lines.

use std::collections::VecDeque;
use std::fmt::Write as _;

use fuzzy_runtime::operator::{
    Command, Console, Key, MAX_FRAME, MAX_PAYLOAD, Param, Refused, Report, Telemetry, kind_name,
    message,
};
use fuzzy_sim::spec::{self, OwnedPathSpec};

use crate::values;

/// One step of a script or one key.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Send STOP.
    Stop,
    /// Send START.
    Start,
    /// Send PING.
    Ping,
    /// Upload this path, or `--path` when `None`.
    Path(Option<OwnedPathSpec>),
    /// Set the speed scale, ‰.
    Speed(u16),
    /// Set the telemetry period, ms.
    TelemetryPeriod(u16),
    /// Say where the robot is now in the path's frame (SET_START).
    Place(message::StartPose),
    /// Wait, ms.
    Wait(u32),
    /// End the session.
    Quit,
}

/// Parses a script: commands separated by `;` or new lines; `#` starts a
/// comment. `source` names where it came from in errors (`--script`,
/// `standard input line 3`).
pub fn parse_script(text: &str, source: &str) -> Result<Vec<Action>, String> {
    let mut out = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for (i, cmd) in line.split(';').enumerate() {
            let cmd = cmd.trim();
            if cmd.is_empty() {
                continue;
            }
            let at = if text.lines().count() > 1 {
                format!("{source}, line {}, command {}", line_no + 1, i + 1)
            } else {
                format!("{source}, command {}", i + 1)
            };
            out.push(parse_action(cmd).map_err(|e| format!("{at} `{cmd}`: {e}"))?);
        }
    }
    Ok(out)
}

const COMMANDS: &str =
    "start, stop, ping, path [SPEC], place X,Y,HEADING, speed F, telemetry MS, wait S or quit";

fn parse_action(cmd: &str) -> Result<Action, String> {
    let (word, arg) = match cmd.split_once(char::is_whitespace) {
        Some((w, a)) => (w, Some(a.trim())),
        None => (cmd, None),
    };
    let none = |a: Action| match arg {
        None => Ok(a),
        Some(_) => Err(format!("`{word}` takes no argument")),
    };
    let need = |what: &str| arg.ok_or_else(|| format!("`{word}` needs {what}"));
    match word.to_ascii_lowercase().as_str() {
        "start" => none(Action::Start),
        "stop" => none(Action::Stop),
        "ping" => none(Action::Ping),
        "quit" => none(Action::Quit),
        "path" => match arg {
            None => Ok(Action::Path(None)),
            Some(s) => {
                let p = spec::parse_path(s).map_err(|e| e.to_string())?;
                sendable(&p)?;
                Ok(Action::Path(Some(p)))
            }
        },
        "place" => {
            let p = spec::parse_start(need("a pose X,Y,HEADING (mm, mm, degrees)")?)
                .map_err(|e| e.to_string())?;
            let centideg = (p.theta().to_degrees() * 100.0).round();
            Ok(Action::Place(message::StartPose {
                x_mm: p.x.round() as i32,
                y_mm: p.y.round() as i32,
                heading_centideg: centideg.clamp(-36_000.0, 36_000.0) as i32,
            }))
        }
        "speed" => {
            let f = values::bounded(need("a scale from 0 to 1")?, 0.0, 1.0, "a speed scale")?;
            Ok(Action::Speed((f * 1000.0).round() as u16))
        }
        "telemetry" => {
            let ms = values::bounded(
                need("a period in ms")?,
                f32::from(message::MIN_TELEMETRY_MS),
                f32::from(message::MAX_TELEMETRY_MS),
                "a telemetry period in ms",
            )?;
            Ok(Action::TelemetryPeriod(ms.round() as u16))
        }
        "wait" => {
            let s = values::bounded(need("a time in seconds")?, 0.0, 86_400.0, "a wait in s")?;
            Ok(Action::Wait((s * 1000.0).round() as u32))
        }
        _ => Err(format!("unknown command; expected {COMMANDS}")),
    }
}

/// Whether the link can carry `path` (at most 16 points, coordinates in
/// range), said as the encoder says it.
pub fn sendable(path: &OwnedPathSpec) -> Result<(), String> {
    let mut payload = [0u8; MAX_PAYLOAD];
    Command::SetPath(path.as_slice())
        .write_payload(&mut payload)
        .map(drop)
        .map_err(|e| e.to_string())
}

/// A script being run: its actions, one at a time, waits kept on the
/// caller's clock.
#[derive(Debug, Clone, Default)]
pub struct Script {
    actions: VecDeque<Action>,
    wait_until: Option<u32>,
}

impl Script {
    /// A script of `actions`.
    pub fn new(actions: Vec<Action>) -> Self {
        Self {
            actions: actions.into(),
            wait_until: None,
        }
    }

    /// Appends actions (read from a pipe as they come).
    pub fn extend(&mut self, actions: Vec<Action>) {
        self.actions.extend(actions);
    }

    /// The next action due at `now_ms` (waits are consumed here); `None`
    /// while waiting or when the script is done.
    pub fn poll(&mut self, now_ms: u32) -> Option<Action> {
        loop {
            if let Some(t) = self.wait_until {
                if now_ms.wrapping_sub(t) > u32::MAX / 2 {
                    return None;
                }
                self.wait_until = None;
            }
            match self.actions.pop_front()? {
                Action::Wait(ms) => self.wait_until = Some(now_ms.wrapping_add(ms)),
                a => return Some(a),
            }
        }
    }

    /// Whether every action was taken and the last wait is over.
    pub fn is_done(&self) -> bool {
        self.actions.is_empty() && self.wait_until.is_none()
    }
}

/// The console's session, sans-IO: actions become frames, received bytes
/// become reports, and both become log lines.
#[derive(Debug)]
pub struct Session {
    console: Console,
    path: Option<OwnedPathSpec>,
    speed_permille: u16,
    log: Vec<String>,
    telemetry: Option<(u32, Telemetry)>,
    telemetry_times: Vec<u32>,
    sent: u32,
    refused: u32,
    nacks: u32,
}

impl Session {
    /// A session with `key`, its first command numbered `first_seq`;
    /// `path` is what `path` without a SPEC sends.
    pub fn new(key: Key, first_seq: u32, path: Option<OwnedPathSpec>) -> Self {
        Self {
            console: Console::new(key, first_seq),
            path,
            speed_permille: 1000,
            log: Vec::new(),
            telemetry: None,
            telemetry_times: Vec::new(),
            sent: 0,
            refused: 0,
            nacks: 0,
        }
    }

    /// The frame for `action` at `now_ms` (logged); `Ok(None)` for waits
    /// and quit; an error (logged too) for a path the link cannot carry.
    pub fn frame(&mut self, action: &Action, now_ms: u32) -> Result<Option<Vec<u8>>, String> {
        let owned;
        let cmd = match action {
            Action::Stop => Command::Stop,
            Action::Start => Command::Start,
            Action::Ping => Command::Ping,
            Action::Speed(v) => {
                self.speed_permille = *v;
                Command::SetParam(Param::SpeedScale(*v))
            }
            Action::TelemetryPeriod(ms) => Command::SetParam(Param::TelemetryPeriod(*ms)),
            Action::Place(p) => Command::SetStart(*p),
            Action::Path(p) => {
                owned = match p.clone().or_else(|| self.path.clone()) {
                    Some(p) => p,
                    None => {
                        let e = "no path to upload: give one (`path SPEC`) or --path".to_owned();
                        self.line(now_ms, &format!("-- {e}"));
                        return Err(e);
                    }
                };
                Command::SetPath(owned.as_slice())
            }
            Action::Wait(_) | Action::Quit => return Ok(None),
        };
        self.frame_of(&cmd, now_ms).map(Some)
    }

    /// The frame for `cmd` at `now_ms`, logged.
    pub fn frame_of(&mut self, cmd: &Command<'_>, now_ms: u32) -> Result<Vec<u8>, String> {
        let mut out = [0u8; MAX_FRAME];
        match self.console.encode(cmd, &mut out) {
            Ok((n, seq)) => {
                self.sent += 1;
                let what = describe_command(cmd);
                self.line(
                    now_ms,
                    &format!(
                        "tx {:<9} seq {seq} {what}| {}",
                        kind_name(cmd.kind()),
                        hex(&out[..n])
                    ),
                );
                Ok(out[..n].to_vec())
            }
            Err(e) => {
                let e = format!("cannot send {}: {e}", kind_name(cmd.kind()));
                self.line(now_ms, &format!("-- {e}"));
                Err(e)
            }
        }
    }

    /// Takes bytes received at `now_ms`: every frame and line error is
    /// logged, telemetry kept for the status line.
    pub fn receive(&mut self, bytes: &[u8], now_ms: u32) {
        let mut rest = bytes;
        let mut lines = Vec::new();
        while let Some(r) = self.console.decode(&mut rest, now_ms) {
            let raw = r.frame.map(|f| hex(f.bytes())).unwrap_or_default();
            let seq = r.frame.map_or(0, |f| f.seq);
            match r.report {
                Ok(report) => {
                    let (what, telemetry) = describe_report(&report);
                    lines.push(format!(
                        "rx {:<9} seq {seq} {what}| {raw}",
                        kind_name(report.kind())
                    ));
                    if let Some(t) = telemetry {
                        self.telemetry = Some((now_ms, t));
                        self.telemetry_times.push(now_ms);
                    }
                    if matches!(report, Report::Nack { .. }) {
                        self.nacks += 1;
                    }
                }
                Err(Refused::Line(e)) => lines.push(format!("rx dropped: line error: {e}")),
                Err(e) => {
                    self.refused += 1;
                    let kind = r.frame.map_or("?", |f| kind_name(f.kind));
                    lines.push(format!("rx dropped: {e}: {kind} seq {seq} | {raw}"));
                }
            }
        }
        for l in lines {
            self.line(now_ms, &l);
        }
    }

    /// Checks the decoder's timeout on a silent line.
    pub fn poll(&mut self, now_ms: u32) {
        let mut lines = Vec::new();
        while let Some(r) = self.console.poll(now_ms) {
            if let Err(e) = r.report {
                lines.push(format!("rx dropped: {e}"));
            }
        }
        for l in lines {
            self.line(now_ms, &l);
        }
    }

    fn line(&mut self, now_ms: u32, text: &str) {
        self.log
            .push(format!("{:>9.3} {text}", f64::from(now_ms) / 1000.0));
    }

    /// The log lines written since the last call.
    pub fn take_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    /// The last telemetry and when it came, ms.
    pub fn telemetry(&self) -> Option<(u32, Telemetry)> {
        self.telemetry
    }

    /// When each telemetry frame came, ms.
    pub fn telemetry_times(&self) -> &[u32] {
        &self.telemetry_times
    }

    /// The speed scale last sent, ‰.
    pub fn speed_scale(&self) -> u16 {
        self.speed_permille
    }

    /// The console's counters.
    pub fn console(&self) -> &Console {
        &self.console
    }

    /// One line for a terminal: the robot's last telemetry and the counters.
    pub fn status(&self, now_ms: u32) -> String {
        let Some((at, t)) = self.telemetry else {
            return format!(
                "{:>7.1} s  no telemetry yet; {} frames sent",
                f64::from(now_ms) / 1000.0,
                self.sent
            );
        };
        let age = now_ms.wrapping_sub(at);
        let stale = if age > 1500 {
            format!("  (telemetry {:.1} s old)", f64::from(age) / 1000.0)
        } else {
            String::new()
        };
        format!(
            "{:>7.1} s  {}{stale}",
            f64::from(now_ms) / 1000.0,
            describe_telemetry(&t)
        )
    }

    /// A summary for the end of the session.
    pub fn summary(&self) -> String {
        let c = self.console.counters();
        let mut s = format!(
            "{} frames sent; {} reports received ({} telemetry, {} NACKs), {} refused (bad MAC {}, replayed {}), {} line errors",
            self.sent,
            c.reports,
            self.telemetry_times.len(),
            self.nacks,
            self.refused,
            c.bad_mac,
            c.replayed,
            c.decoder.bad_checksum + c.decoder.bad_length + c.decoder.truncated
        );
        if let [first, .., last] = self.telemetry_times[..] {
            let span = f64::from(last.wrapping_sub(first)) / 1000.0;
            if span > 0.0 {
                let hz = (self.telemetry_times.len() - 1) as f64 / span;
                let _ = write!(s, "; telemetry at {hz:.1} Hz");
            }
        }
        s
    }
}

fn hex(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len() * 3);
    for (i, b) in bytes.iter().enumerate() {
        let _ = write!(s, "{}{b:02X}", if i == 0 { "" } else { " " });
    }
    s
}

fn describe_command(cmd: &Command<'_>) -> String {
    match cmd {
        Command::SetPath(p) => format!("{p} "),
        Command::SetParam(Param::SpeedScale(v)) => format!("speed scale {v} permille "),
        Command::SetParam(Param::TelemetryPeriod(v)) => format!("telemetry every {v} ms "),
        _ => String::new(),
    }
}

fn describe_report(r: &Report) -> (String, Option<Telemetry>) {
    match r {
        Report::Telemetry(t) => (format!("{} ", describe_telemetry(t)), Some(*t)),
        Report::Ack { kind, seq } => (format!("of {} seq {seq} ", kind_name(*kind)), None),
        Report::Nack { kind, seq, reason } => (
            format!("of {} seq {seq}: {reason} ", kind_name(*kind)),
            None,
        ),
    }
}

/// The telemetry in one line.
pub fn describe_telemetry(t: &Telemetry) -> String {
    use message::state;
    let run = if t.stopped() { "STOPPED" } else { "running" };
    let mut flags = String::new();
    if t.state & state::UNAUTHENTICATED_STOP != 0 {
        flags.push_str(" (by an unauthenticated STOP)");
    }
    if t.state & state::PATH_DONE != 0 {
        flags.push_str(" path done");
    }
    if t.state & state::HAS_PATH == 0 {
        flags.push_str(" no path uploaded");
    }
    format!(
        "{run}{flags} t {} ms x {} y {} mm th {:.2} deg e {} mm e' {} mm/s v {}/{} mm/s scale {} permille SIPs lost {} | robot: seq {} bad CRC {} bad MAC {} replayed {} STOPs {}",
        t.time_ms,
        t.x_mm,
        t.y_mm,
        f64::from(t.heading_cdeg) / 100.0,
        t.e_mm,
        t.de_mm_s,
        t.v_left,
        t.v_right,
        t.speed_permille,
        t.sips_lost,
        t.last_seq,
        t.bad_checksum,
        t.bad_mac,
        t.replayed,
        t.stops
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::operator::{Secret, load_key};

    #[test]
    fn scripts_parse_and_errors_say_where() {
        let a = parse_script(
            "start; path circle:0,1500,1500; wait 5; speed 0.5 # half\nstop; telemetry 200; ping",
            "--script",
        )
        .unwrap();
        assert_eq!(a.len(), 7);
        assert_eq!(a[2], Action::Wait(5000));
        assert_eq!(a[3], Action::Speed(500));
        assert_eq!(a[5], Action::TelemetryPeriod(200));
        let e = parse_script("start; go", "--script").unwrap_err();
        assert!(
            e.starts_with("--script, command 2 `go`: unknown command"),
            "{e}"
        );
        let e = parse_script("speed 2", "--script").unwrap_err();
        assert!(e.contains("from 0 to 1"), "{e}");
        let e = parse_script("start\nwait", "x").unwrap_err();
        assert_eq!(
            e,
            "x, line 2, command 1 `wait`: `wait` needs a time in seconds"
        );
        let e = parse_script("stop now", "x").unwrap_err();
        assert!(e.contains("takes no argument"), "{e}");
        let e = parse_script("path circle:0,0", "x").unwrap_err();
        assert!(e.starts_with("x, command 1 `path circle:0,0`: "), "{e}");
        // SET_START: where the robot is, mm, mm, degrees from the x-axis.
        let a = parse_script("place 2000,1500,90", "x").unwrap();
        assert_eq!(
            a,
            [Action::Place(message::StartPose {
                x_mm: 2000,
                y_mm: 1500,
                heading_centideg: 9000
            })]
        );
        let e = parse_script("place", "x").unwrap_err();
        assert!(e.contains("needs a pose X,Y,HEADING"), "{e}");
        assert!(parse_script("place 1,2", "x").is_err());
    }

    #[test]
    fn the_script_keeps_its_waits() {
        let mut s = Script::new(parse_script("start; wait 1; stop; wait 0.5", "s").unwrap());
        assert_eq!(s.poll(0), Some(Action::Start));
        assert_eq!(s.poll(0), None);
        assert_eq!(s.poll(999), None);
        assert_eq!(s.poll(1000), Some(Action::Stop));
        // A wait starts when the script reaches it.
        assert_eq!(s.poll(1000), None);
        assert!(!s.is_done());
        assert_eq!(s.poll(1499), None);
        assert!(!s.is_done());
        assert_eq!(s.poll(1500), None);
        assert!(s.is_done());
    }

    #[test]
    fn keys_never_show() {
        let k = Secret("00112233445566778899aabbccddeeff".into());
        assert_eq!(format!("{k:?}"), "Secret(..)");
        let bad = Secret("00112233445566778899aabbccddeeXX".into());
        let e = load_key(Some(&bad), None).unwrap_err().to_string();
        assert!(!e.contains("0011"), "{e}");
        assert!(
            e.starts_with("--key: a key is 32 hexadecimal digits"),
            "{e}"
        );
        assert!(load_key(Some(&k), None).is_ok());
    }

    #[test]
    fn a_session_logs_what_it_sends() {
        let key = Key::new([7; 16]);
        let mut s = Session::new(key, 42, None);
        let f = s.frame(&Action::Start, 1500).unwrap().unwrap();
        assert_eq!(f.len(), 18);
        assert!(s.frame(&Action::Path(None), 1600).is_err());
        let log = s.take_log();
        assert!(
            log[0].starts_with("    1.500 tx START     seq 42 | A5 5A 0D 02 2A 00 00 00"),
            "{log:?}"
        );
        assert!(log[1].contains("no path to upload"), "{log:?}");
        let far = spec::parse_path("circle:0,0,1000").unwrap();
        assert!(s.frame(&Action::Path(Some(far)), 0).unwrap().is_some());
    }
}
