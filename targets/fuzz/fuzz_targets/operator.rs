//! Feeds arbitrary bytes to the operator link's station and console in
//! arbitrary slices and with an advancing clock, and flips bits in a
//! valid frame chosen by the input.
#![no_main]

use fuzzy_runtime::operator::{
    Command, Console, Event, Frame, Key, MAX_FRAME, Param, REPORT_BUFFER, Station, Telemetry,
};
use fuzzy_runtime::path::PathSpec;
use libfuzzer_sys::fuzz_target;

const KEY: Key = Key::new(*b"fuzz-target-key!");

fuzz_target!(|data: &[u8]| {
    let Some((&mode, stream)) = data.split_first() else {
        return;
    };
    // The first byte chooses chunk sizes and clock steps; the rest is the stream.
    let chunk = usize::from(mode & 0x1F) + 1;
    let step = u32::from(mode >> 5) * 60;
    let mut st = Station::new(KEY);
    let mut console = Console::new(KEY, 1);
    let mut out = [0u8; REPORT_BUFFER];
    let mut now = 0u32;
    for part in stream.chunks(chunk) {
        let mut rest = part;
        while let Some(ev) = st.decode(&mut rest, now) {
            // Without the key nothing but STOP is ever acted on.
            assert!(matches!(ev, Event::Dropped(_) | Event::Stop { authenticated: false }));
        }
        let mut rest = part;
        while console.decode(&mut rest, now).is_some() {}
        while st.transmit(now, &Telemetry::default(), &mut out).unwrap().is_some() {}
        let _ = Frame::parse(part);
        now = now.wrapping_add(step);
    }
    while st.poll(now.wrapping_add(1000)).is_some() {}
    assert!(st.stopped());
    assert_eq!(st.counters().good, 0);

    // A valid frame with the stream's bytes XORed in: refused, or a STOP.
    let pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];
    let cmd = match mode % 4 {
        0 => Command::Start,
        1 => Command::SetParam(Param::SpeedScale(300)),
        2 => Command::SetPath(PathSpec::Polyline { points: &pts[..], closed: false }),
        _ => Command::Ping,
    };
    let mut frame = [0u8; MAX_FRAME];
    let (n, _) = Console::new(KEY, 7).encode(&cmd, &mut frame).unwrap();
    let mut changed = false;
    for (b, x) in frame[..n].iter_mut().zip(stream) {
        *b ^= x;
        changed |= *x != 0;
    }
    let mut st = Station::new(KEY);
    let mut rest = &frame[..n];
    while let Some(ev) = st.decode(&mut rest, 0) {
        if changed {
            assert!(matches!(ev, Event::Dropped(_) | Event::Stop { .. }), "{ev:?}");
        }
    }
});
