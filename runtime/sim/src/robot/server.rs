//! The virtual robot on a TCP port: one client at a time.

use std::io::{self, ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

use super::{SimConfig, VirtualRobot};
use fuzzy_runtime::kinematics::Pose;

/// Where the Pioneer simulators listen: loopback, port 8101.
pub const DEFAULT_SIM_ADDR: &str = "127.0.0.1:8101";

/// How often the server ticks the robot and polls the socket.
const TICK: Duration = Duration::from_millis(5);

/// A running TCP server around a [`VirtualRobot`]. Dropping it stops the
/// server.
#[derive(Debug)]
pub struct SimServer {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    robot: Arc<Mutex<VirtualRobot>>,
    clients: Arc<Mutex<u32>>,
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

    /// Clients served so far (finished or current).
    pub fn clients(&self) -> u32 {
        *self.clients.lock().unwrap_or_else(PoisonError::into_inner)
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
/// `config` on a background thread, one client at a time. When a client
/// leaves, the robot is closed and stopped where it stands, and the next
/// client can connect.
pub fn serve_tcp(addr: impl ToSocketAddrs, config: SimConfig) -> io::Result<SimServer> {
    let listener = TcpListener::bind(addr)?;
    listener.set_nonblocking(true)?;
    let local = listener.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    let robot = Arc::new(Mutex::new(VirtualRobot::new(config)));
    let clients = Arc::new(Mutex::new(0));
    let thread = {
        let (stop, robot, clients) = (stop.clone(), robot.clone(), clients.clone());
        thread::Builder::new()
            .name("virtual-p3dx".into())
            .spawn(move || run(listener, stop, robot, clients))?
    };
    Ok(SimServer {
        addr: local,
        stop,
        robot,
        clients,
        thread: Some(thread),
    })
}

fn run(
    listener: TcpListener,
    stop: Arc<AtomicBool>,
    robot: Arc<Mutex<VirtualRobot>>,
    clients: Arc<Mutex<u32>>,
) {
    let epoch = Instant::now();
    let now_ms = || epoch.elapsed().as_millis() as u32;
    while !stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                *clients.lock().unwrap_or_else(PoisonError::into_inner) += 1;
                let _ = serve_client(stream, &stop, &robot, now_ms);
                robot
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .disconnect();
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                // No client: time still passes for the robot.
                let _ = robot
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .tick(now_ms());
                thread::sleep(TICK);
            }
            Err(_) => thread::sleep(TICK),
        }
    }
}

fn serve_client(
    mut stream: TcpStream,
    stop: &AtomicBool,
    robot: &Mutex<VirtualRobot>,
    now_ms: impl Fn() -> u32,
) -> io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(TICK))?;
    stream.set_nodelay(true)?;
    let mut buf = [0u8; 512];
    while !stop.load(Ordering::SeqCst) {
        let n = match stream.read(&mut buf) {
            Ok(0) => return Ok(()),
            Ok(n) => n,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => 0,
            Err(e) => return Err(e),
        };
        let out = {
            let mut r = robot.lock().unwrap_or_else(PoisonError::into_inner);
            let now = now_ms();
            // Bytes are stamped with the previous tick's time; tick first.
            let mut out = r.tick(now);
            r.feed(&buf[..n]);
            out.extend(r.tick(now));
            out
        };
        if !out.is_empty() {
            stream.write_all(&out)?;
        }
    }
    Ok(())
}
