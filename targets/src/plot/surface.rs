//! Membership functions and control surfaces.
