//! The two transports: TCP (simulators, networked robots) and the serial
//! port (a robot's RS-232).

use std::boxed::Box;
use std::io;
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Where the Pioneer simulators listen.
pub const DEFAULT_TCP_ADDR: &str = "127.0.0.1:8101";

/// The baud rates Pioneer controllers use on their host port.
pub const SERIAL_BAUDS: [u32; 2] = [9600, 38400];

/// The read timeout the transports are set up with, so a driver's loop
/// keeps time even when nothing arrives.
pub const READ_TIMEOUT: Duration = Duration::from_millis(10);

/// Connects to a robot or simulator over TCP, with Nagle off (packets are
/// small and latency matters) and a [`READ_TIMEOUT`].
pub fn connect_tcp(addr: impl ToSocketAddrs) -> io::Result<TcpStream> {
    let stream = TcpStream::connect(addr)?;
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(READ_TIMEOUT))?;
    Ok(stream)
}

/// Opens a serial port at `baud` (8 data bits, no parity, 1 stop bit, no
/// flow control), with a [`READ_TIMEOUT`].
pub fn open_serial(
    path: &str,
    baud: u32,
) -> Result<Box<dyn serialport::SerialPort>, serialport::Error> {
    serialport::new(path, baud)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(READ_TIMEOUT)
        .open()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_serial_port_is_an_error_not_a_panic() {
        let err = open_serial("/dev/this-port-does-not-exist", SERIAL_BAUDS[0]);
        assert!(err.is_err());
    }

    #[test]
    fn tcp_connect_sets_options() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let s = connect_tcp(listener.local_addr().unwrap()).unwrap();
        assert!(s.nodelay().unwrap());
        // The kernel rounds the timeout up to its clock tick.
        let t = s.read_timeout().unwrap().unwrap();
        assert!(t >= READ_TIMEOUT && t < READ_TIMEOUT * 5, "{t:?}");
    }
}
