//! Membership functions of fuzzylite 6's terms.
