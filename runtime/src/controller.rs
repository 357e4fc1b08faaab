//! The interface every generated controller implements.

/// A fuzzy controller with `I` inputs and `O` outputs, evaluated in the
/// units its `.fz` declares (e.g. mm and mm/s in, mm/s out), as integers.
///
/// Generated code implements this for both its fixed-point and float
/// evaluators; the control loop ([`crate`]'s path follower) is generic over
/// it, so the same loop drives the interpreter on a host and the integer
/// code on an MCU.
pub trait Controller<const I: usize, const O: usize> {
    /// Evaluates the controller. Inputs outside the declared ranges are
    /// clamped to them; the result is in the outputs' declared units.
    fn eval(&mut self, inputs: [i32; I]) -> [i32; O];
}
