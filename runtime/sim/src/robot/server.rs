//! The virtual robot on a TCP port: one client at a time; another that
//! connects meanwhile is told so at once, and an idle client is dropped.

use std::io::{self, ErrorKind, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use super::{SimConfig, VirtualRobot};
use fuzzy_runtime::kinematics::Pose;

/// Where the Pioneer simulators listen: loopback, port 8101.
pub const DEFAULT_SIM_ADDR: &str = "127.0.0.1:8101";

/// How often the server ticks the robot and polls the socket.
const TICK: Duration = Duration::from_millis(5);

/// How the TCP server treats its clients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServeOptions {
    /// A client that sends no valid packet for this long is told so and
    /// its connection closed, so that the next client can be served.
    ///
    /// The robot's own watchdog has stopped the wheels long before
    /// (after `watchdog_ms`, 2 s, as a P3-DX does); every live P2OS client
    /// sends at least a PULSE a second. The default, 5 s, is over twice
    /// the watchdog, so a client is never dropped while the robot would
    /// still be moving for it.
    pub idle_timeout: Duration,
    /// How long a write to a client may block (a client that stops reading
    /// would otherwise stall the server once the socket's buffer is full).
    pub write_timeout: Duration,
}

impl Default for ServeOptions {
    fn default() -> Self {
        Self {
            idle_timeout: Duration::from_secs(5),
            write_timeout: Duration::from_secs(1),
        }
    }
}

/// What a client that connects while another is served reads before its
/// connection is closed.
pub const BUSY_MESSAGE: &str = "fuzzyc robot: busy: another client is connected \
                                (one client at a time); try again when it leaves\n";

/// What a client idle for `timeout` reads before its connection is closed.
pub fn idle_message(timeout: Duration) -> String {
    format!(
        "fuzzyc robot: no packet from this client for {} s: closing the connection\n",
        timeout.as_secs_f32()
    )
}

/// At most this many refused clients are being told [`BUSY_MESSAGE`] at
/// once; beyond, a connection is closed without it.
const MAX_REFUSING: usize = 16;

/// Counters shared with the server thread.
#[derive(Debug, Default)]
struct Counters {
    clients: AtomicU32,
    refused: AtomicU32,
    dropped_idle: AtomicU32,
    refusing: AtomicUsize,
}

/// A running TCP server around a [`VirtualRobot`]. Dropping it stops the
/// server.
#[derive(Debug)]
pub struct SimServer {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    robot: Arc<Mutex<VirtualRobot>>,
    counters: Arc<Counters>,
    thread: Option<JoinHandle<()>>,
}

impl SimServer {
    /// The address bound (useful with port 0).
    pub const fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The robot's true pose now.
    pub fn world_pose(&self) -> Pose {
        self.robot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .world_pose()
    }

    /// Runs `f` on the served robot (its counters, its record of a run:
    /// [`VirtualRobot::record_sips`]), holding it for as long as `f` runs.
    pub fn with_robot<R>(&self, f: impl FnOnce(&mut VirtualRobot) -> R) -> R {
        f(&mut self.robot.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Clients served so far (finished or current).
    pub fn clients(&self) -> u32 {
        self.counters.clients.load(Ordering::SeqCst)
    }

    /// Clients refused so far because another was being served.
    pub fn refused(&self) -> u32 {
        self.counters.refused.load(Ordering::SeqCst)
    }

    /// Clients dropped so far for sending nothing for the idle timeout.
    pub fn dropped_idle(&self) -> u32 {
        self.counters.dropped_idle.load(Ordering::SeqCst)
    }

    /// Stops the server and waits for its thread.
    pub fn shutdown(mut self) {
        self.stop_now();
    }

    /// Blocks until the server stops (it stops only on [`SimServer::shutdown`]
    /// from another handle or an accept error); for a foreground command.
    pub fn wait(mut self) {
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }

    fn stop_now(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for SimServer {
    fn drop(&mut self) {
        self.stop_now();
    }
}

/// Binds `addr` (use [`DEFAULT_SIM_ADDR`] for the usual loopback port, or
/// port 0 for any free one) and serves a [`VirtualRobot`] built from
/// `config` on a background thread, one client at a time, with the
/// default [`ServeOptions`].
pub fn serve_tcp(addr: impl ToSocketAddrs, config: SimConfig) -> io::Result<SimServer> {
    serve_tcp_with(addr, config, ServeOptions::default())
}

/// [`serve_tcp`] with `options`. One client at a time: a client that
/// connects while another is served reads [`BUSY_MESSAGE`] and its
/// connection is closed at once; a client that sends no valid packet for
/// `options.idle_timeout` reads [`idle_message`] and is dropped. When a
/// client leaves or is dropped, the robot is closed and stopped where it
/// stands, and the next client can connect.
pub fn serve_tcp_with(
    addr: impl ToSocketAddrs,
    config: SimConfig,
    options: ServeOptions,
) -> io::Result<SimServer> {
    let listener = TcpListener::bind(addr)?;
    listener.set_nonblocking(true)?;
    let local = listener.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    let robot = Arc::new(Mutex::new(VirtualRobot::new(config)));
    let counters = Arc::new(Counters::default());
    let thread = {
        let (stop, robot, counters) = (stop.clone(), robot.clone(), counters.clone());
        thread::Builder::new()
            .name("virtual-p3dx".into())
            .spawn(move || run(&listener, &stop, &robot, &counters, options))?
    };
    Ok(SimServer {
        addr: local,
        stop,
        robot,
        counters,
        thread: Some(thread),
    })
}

/// The client being served.
struct Client {
    stream: TcpStream,
    /// When it last sent a valid packet (or connected).
    heard: Instant,
}

/// What one step of a client gave.
enum Served {
    /// Still there; this many bytes came.
    Open(usize),
    /// It closed the connection, or the connection failed.
    Gone,
}

impl Client {
    fn new(stream: TcpStream, options: &ServeOptions) -> io::Result<Self> {
        stream.set_nonblocking(false)?;
        stream.set_read_timeout(Some(TICK))?;
        stream.set_write_timeout(Some(options.write_timeout))?;
        stream.set_nodelay(true)?;
        Ok(Self {
            stream,
            heard: Instant::now(),
        })
    }

    /// Reads what came (waiting at most a [`TICK`]), feeds it to the robot,
    /// lets the robot's time run and writes what it sends.
    fn step(&mut self, robot: &Mutex<VirtualRobot>, now_ms: u32) -> Served {
        let mut buf = [0u8; 512];
        let n = match self.stream.read(&mut buf) {
            Ok(0) => return Served::Gone,
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) =>
            {
                0
            }
            Err(_) => return Served::Gone,
        };
        let out = {
            let mut r = robot.lock().unwrap_or_else(PoisonError::into_inner);
            // Bytes are stamped with the previous tick's time; tick first.
            let mut out = r.tick(now_ms);
            let before = r.packets_heard();
            r.feed(&buf[..n]);
            if r.packets_heard() != before {
                self.heard = Instant::now();
            }
            out.extend(r.tick(now_ms));
            out
        };
        if !out.is_empty() && self.stream.write_all(&out).is_err() {
            return Served::Gone;
        }
        Served::Open(n)
    }

    /// Serves what the client already sent, to the end: whether it is still
    /// connected. A client that sent its last packets and closed just
    /// before the next one connected is not "busy": its bytes and its close
    /// are already queued, and are read here before the next is judged.
    fn still_there(&mut self, robot: &Mutex<VirtualRobot>, now_ms: impl Fn() -> u32) -> bool {
        // Bounded: a client that keeps sending is there.
        for _ in 0..64 {
            match self.step(robot, now_ms()) {
                Served::Gone => return false,
                Served::Open(0) => return true,
                Served::Open(_) => {}
            }
        }
        true
    }

    /// Tells the client why, and closes the connection.
    fn close_with(self, message: &str) {
        let mut s = self.stream;
        let _ = s.write_all(message.as_bytes());
        let _ = s.shutdown(Shutdown::Both);
    }
}

fn run(
    listener: &TcpListener,
    stop: &AtomicBool,
    robot: &Mutex<VirtualRobot>,
    counters: &Arc<Counters>,
    options: ServeOptions,
) {
    let epoch = Instant::now();
    let now_ms = || epoch.elapsed().as_millis() as u32;
    let mut current: Option<Client> = None;
    let end = |robot: &Mutex<VirtualRobot>| {
        robot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .disconnect();
    };
    while !stop.load(Ordering::SeqCst) {
        if let Some(mut c) = current.take() {
            match c.step(robot, now_ms()) {
                Served::Gone => end(robot),
                Served::Open(_) if c.heard.elapsed() >= options.idle_timeout => {
                    counters.dropped_idle.fetch_add(1, Ordering::SeqCst);
                    c.close_with(&idle_message(options.idle_timeout));
                    end(robot);
                }
                Served::Open(_) => current = Some(c),
            }
        } else {
            // No client: time still passes for the robot.
            let _ = robot
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .tick(now_ms());
            thread::sleep(TICK);
        }
        // Everyone waiting to connect gets an answer now.
        loop {
            match listener.accept() {
                Ok((stream, _)) => {
                    if current
                        .as_mut()
                        .is_some_and(|c| !c.still_there(robot, now_ms))
                    {
                        current = None;
                        end(robot);
                    }
                    if current.is_some() {
                        counters.refused.fetch_add(1, Ordering::SeqCst);
                        refuse(stream, counters);
                    } else if let Ok(c) = Client::new(stream, &options) {
                        counters.clients.fetch_add(1, Ordering::SeqCst);
                        current = Some(c);
                    }
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(_) => {
                    thread::sleep(TICK);
                    break;
                }
            }
        }
    }
}

/// Tells a client the robot is busy and closes its connection, on a thread
/// of its own so that the client being served never waits for it.
fn refuse(stream: TcpStream, counters: &Arc<Counters>) {
    if counters.refusing.fetch_add(1, Ordering::SeqCst) >= MAX_REFUSING {
        counters.refusing.fetch_sub(1, Ordering::SeqCst);
        let _ = stream.shutdown(Shutdown::Both);
        return;
    }
    let shared = counters.clone();
    let spawned = thread::Builder::new()
        .name("virtual-p3dx-busy".into())
        .spawn(move || {
            let mut s = stream;
            let _ = s.set_nonblocking(false);
            let _ = s.set_write_timeout(Some(Duration::from_millis(500)));
            let _ = s.write_all(BUSY_MESSAGE.as_bytes());
            // FIN after the message; then read what the client sent until it
            // closes (at most 1 s), so the close is not a reset that could
            // discard the message before the client reads it.
            let _ = s.shutdown(Shutdown::Write);
            let _ = s.set_read_timeout(Some(Duration::from_millis(100)));
            let until = Instant::now() + Duration::from_secs(1);
            let mut buf = [0u8; 256];
            while Instant::now() < until {
                match s.read(&mut buf) {
                    Ok(0) => break,
                    Ok(_) => {}
                    Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
                    Err(_) => break,
                }
            }
            shared.refusing.fetch_sub(1, Ordering::SeqCst);
        });
    if spawned.is_err() {
        // No thread: the socket went with the closure, closed unanswered.
        counters.refusing.fetch_sub(1, Ordering::SeqCst);
    }
}
