//! Results on disk: the output directory and manifest, the resolved study, the Arrow
//! tables and their Parquet part files.

pub mod columns;
pub mod layout;
pub mod parquet;
pub mod provenance;
pub mod read;
pub mod resolved;
pub mod run;
pub mod schema;
pub mod shard;
pub mod tables;
