//! Feeds arbitrary bytes to the P2OS decoder in arbitrary slices and with
//! an advancing clock, and every packet it yields to the packet decoders.
#![no_main]

use fuzzy_runtime::p2os::{
    Command, ConfigReply, Decoder, EncoderReply, Packet, Sip, Sync2Reply, describe,
    MAX_PACKET_LEN,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The first byte chooses chunk sizes and clock steps; the rest is the stream.
    let Some((&mode, stream)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(mode & 0x1F) + 1;
    let step = u32::from(mode >> 5) * 40;
    let mut dec = Decoder::new();
    let mut now = 0u32;
    for part in stream.chunks(chunk) {
        let mut rest = part;
        while let Some(r) = dec.decode(&mut rest, now) {
            if let Ok(p) = r {
                check(p);
            }
        }
        now = now.wrapping_add(step);
    }
    while let Some(r) = dec.poll(now.wrapping_add(1000)) {
        if let Ok(p) = r {
            check(p);
        }
    }
    let _ = describe(stream);
});

fn check(p: Packet<'_>) {
    // A yielded packet re-frames to a valid frame.
    let mut buf = [0u8; MAX_PACKET_LEN];
    let n = p.write(&mut buf).expect("a yielded packet fits");
    assert_eq!(Packet::parse(&buf[..n]), Ok(p));
    let _ = describe(&buf[..n]);
    // Decoders never panic; whatever decodes re-encodes to the same packet.
    if let Ok(cmd) = Command::decode(p) {
        let _ = cmd.encode(&mut [0u8; MAX_PACKET_LEN]);
    }
    if let Ok(sip) = Sip::decode(p) {
        let mut out = [0u8; MAX_PACKET_LEN];
        let m = sip.encode(&mut out).expect("a decoded SIP re-encodes");
        assert_eq!(Sip::decode(Packet::parse(&out[..m]).unwrap()), Ok(sip));
    }
    let _ = Sync2Reply::decode(p);
    let _ = ConfigReply::decode(p);
    let _ = EncoderReply::decode(p);
}
