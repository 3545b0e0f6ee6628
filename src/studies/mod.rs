//! Studies over many seeds: Table 2 of \[SY17\] ([`table2`]) and the prefilter-order sweep
//! ([`sweep`]), re-exported here.

pub mod sweep;
pub mod table2;
pub mod validation;

pub use sweep::*;
pub use table2::*;
pub use validation::*;
