//! ESLAS experiments (paper Sec. V): the layer cores composed in one process without DDS,
//! the evaluation conditions, the protocol's statistics and the figures.

pub mod config;
pub mod pipeline;
pub mod plots;
pub mod recorder;
pub mod records;
pub mod report;
pub mod smdp_q;
pub mod stats;
pub mod summary;
