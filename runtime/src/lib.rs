//! The `no_std` runtime shared by generated fuzzy controllers and the robot loop.
//!
//! - [`controller`]: the [`Controller`] trait generated code implements.
//! - [`p2os`]: the Pioneer protocol, sans-IO (codec, decoder, link state machine).
//! - [`path`]: path errors e (mm) for circles, ellipses and polylines, and e′.
//! - [`kinematics`]: the differential-drive model (6).
//! - [`control`]: the path-following step tying them together ([`control::PathFollower`]).
//! - [`operator`]: the operator's radio link, sans-IO: STOP, START, a path
//!   and parameters in, telemetry out, framed, checksummed and authenticated.
//!
//! With the `std` feature: `host` (TCP and serial adapters). The virtual
//! Pioneer 3-DX and the closed-loop simulator are in the `fuzzy-sim` crate.
#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod control;
pub mod controller;
#[cfg(feature = "std")]
pub mod host;
pub mod kinematics;
pub mod operator;
pub mod p2os;
pub mod path;

pub use controller::Controller;
