// `if` rules over three inputs with product AND, and unsigned carriers.
fuzzy_macros::fuzzy! {
    controller heater {
        input temp: i16 in 0 ..= 400 { Cold = ramp(200, 0) Hot = ramp(200, 400) }
        input hum: u8 in 0 ..= 100 { Dry = ramp(60, 20) Wet = ramp(20, 60) }
        input door: u8 in 0 ..= 1 { Shut = ramp(1, 0) Open = ramp(0, 1) }
        output power: u8 in 0 ..= 255 { Off = 0 Low = 80 Full = 250 }
        default power = 0;
        and = product;
        if temp is Cold and door is Shut then power is Full;
        if temp is Cold and door is Open then power is Low;
        if temp is Hot then power is Off;
        if hum is Wet and temp is Cold then power is Full;
        if hum is Dry and temp is Hot then power is Off;
    }
}

fn main() {
    let out = heater::eval(heater::Inputs { temp: 0, hum: 80, door: 0 });
    assert_eq!(out.power, 250);
}
