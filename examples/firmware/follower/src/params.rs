//! What the recorded run and the firmware agree on (the host test includes
//! this file too): the path in the odometry frame, the robot profile and the
//! SIP period.
//!
//! The virtual robot starts at odometry (0, 0) heading along +x; the circle
//! of radius 1.5 m (the radius of `docs/paper.md`) centred 2 m to its left
//! puts it 500 mm outside the circle, moving counter-clockwise along it: the
//! paper's Fig. 7 start.

use fuzzy_runtime::p2os::{P3DX, RobotProfile};
use fuzzy_runtime::path::{PathSpec, Point};

/// The path followed: a circle of radius 1500 mm centred at (0, 2000) mm.
pub const PATH: PathSpec<&'static [Point]> = PathSpec::Circle {
    center: (0.0, 2000.0),
    radius: 1500.0,
};

/// The robot: a stock Pioneer 3-DX (DistConvFactor 0.485).
pub const PROFILE: RobotProfile = P3DX;

/// The SIP period, ms: one control step per SIP.
pub const SIP_PERIOD_MS: u32 = 100;
