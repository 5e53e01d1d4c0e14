//! Onboard control: the phase-plane attitude controller that flies commanded attitudes, the
//! entry guidance that commands its bank (and the reference table it flies against), and the
//! terminal-descent throttle law with the rule that chooses where it starts.

mod attitude;
mod entry_guidance;
mod entry_reference;
mod separation;
mod terminal_descent;

pub use attitude::*;
pub use entry_guidance::*;
pub use entry_reference::*;
pub use separation::*;
pub use terminal_descent::*;
