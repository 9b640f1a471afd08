//! Analysis of packings: what the paper measures (its Figs. 15–19) and what a granular-mechanics
//! user expects next to it.

mod contacts;

pub use contacts::{default_contact_tolerance, detect_contacts, DEFAULT_CONTACT_TOLERANCE};
