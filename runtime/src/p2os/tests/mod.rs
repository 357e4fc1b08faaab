//! Tests across the codec: published vectors, hand-laid SIPs, the link.

mod link;
mod props;
mod vectors;
