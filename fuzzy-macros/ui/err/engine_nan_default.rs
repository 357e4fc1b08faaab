// An engine outside the fixed-point class whose output defaults to NaN:
// no integer code stands for it, so the error says how to declare one.
fuzzy_macros::fuzzy! {
    controller dimmer {
        input ambient in 0.0 ..= 1.0 {
            Dark   = tri(0.0, 0.25, 0.5)
            Bright = tri(0.5, 0.75, 1.0)
        }
        output power in 0.0 ..= 1.0 { Low = 0.2  High = 0.8 }
        default power = nan;
        rules power by ambient { Dark: High  Bright: Low }
    }
}

fn main() {}
