//! The closed-loop experiment of Sec. 4.3 of \[SY17\] and the pipeline around it, in three parts
//! re-exported here:
//! - [`simulation`]: exciting signal, measurement noise, RK4 integration of the robot;
//! - [`pipeline`]: the run itself and the caching [`Lab`];
//! - [`report`]: the result types that cross to JSON and JavaScript.

pub mod pipeline;
pub mod report;
pub mod simulation;

pub use pipeline::*;
pub use report::*;
pub use simulation::*;
