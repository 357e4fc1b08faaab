//! `fuzzyc operator` itself, run as the command line runs it (its socket,
//! wall clock and log file), against an operator station served over
//! loopback TCP on a thread.

use std::io::{ErrorKind, Read, Write};
use std::net::TcpListener;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use fuzzy_runtime::operator::{Event, Key, Param, REPORT_BUFFER, Station, Telemetry};
use fuzzyc::commands::operator::OperatorArgs;

const KEY_HEX: &str = "6f70657261746f722d636c692d6b6579";

/// Serves one client: feeds the station what arrives, sends what it has
/// to send; returns the station's events once the client hangs up.
fn serve(listener: TcpListener) -> (Vec<Event>, Station) {
    let (mut sock, _) = listener.accept().unwrap();
    sock.set_read_timeout(Some(Duration::from_millis(5)))
        .unwrap();
    let mut station = Station::new(Key::from_hex(KEY_HEX).unwrap());
    let start = Instant::now();
    let mut events = Vec::new();
    let mut buf = [0u8; 256];
    let mut out = [0u8; REPORT_BUFFER];
    loop {
        let now = start.elapsed().as_millis() as u32;
        let n = match sock.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => 0,
            Err(_) => break,
        };
        let mut rest = &buf[..n];
        while let Some(ev) = station.decode(&mut rest, now) {
            events.push(ev);
        }
        let base = Telemetry {
            time_ms: now,
            ..Telemetry::default()
        };
        while let Some(n) = station.transmit(now, &base, &mut out).unwrap() {
            if sock.write_all(&out[..n]).is_err() {
                return (events, station);
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the client never left"
        );
    }
    (events, station)
}

#[test]
fn the_console_sends_its_script_and_logs_every_frame() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let server = std::thread::spawn(move || serve(listener));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("operator-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("session.log");
    let key_file = dir.join("robot.key");
    std::fs::write(&key_file, format!("{KEY_HEX}\n")).unwrap();
    // As `fuzzyc operator --tcp ADDR --key-file robot.key --log session.log
    // --seq 500 --script "..."` parses.
    let args = OperatorArgs {
        tcp: Some(addr),
        serial: None,
        baud: 9600,
        key: None,
        key_file: Some(key_file),
        path: None,
        script: Some("start; speed 0.5; path circle:0,1500,1500; wait 1.2; stop; wait 0.3".into()),
        log: Some(log.clone()),
        seq: Some(500),
    };
    let code = fuzzyc::commands::operator::run(&args).unwrap();
    assert_eq!(code, ExitCode::SUCCESS);
    let (events, station) = server.join().unwrap();
    assert_eq!(
        events,
        [
            Event::Start,
            Event::Param(Param::SpeedScale(500)),
            Event::Path,
            Event::Stop {
                authenticated: true
            }
        ]
    );
    assert!(station.stopped());
    assert_eq!(station.last_seq(), 503);
    let text = std::fs::read_to_string(&log).unwrap();
    println!("{text}");
    assert!(
        text.contains("tx START     seq 500 | A5 5A 0D 02 F4 01 00 00"),
        "{text}"
    );
    assert!(text.contains("tx SET_PATH  seq 502 circle, centre (0, 1500) mm, R = 1500 mm"));
    assert!(text.contains("rx ACK       seq") && text.contains("of STOP seq 503"));
    let telemetry = text.lines().filter(|l| l.contains("rx TELEMETRY")).count();
    assert!(telemetry >= 3, "{telemetry} telemetry frames in 1.5 s");
    assert!(!text.contains(KEY_HEX), "the key is never logged");
}
