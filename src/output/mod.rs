//! Results on disk: the output directory and manifest, the resolved study, the Arrow
//! tables and their Parquet part files, the lock of their writers and the atomic
//! replacement of rows.

pub mod columns;
pub mod extend;
pub mod layout;
pub mod lock;
pub mod parquet;
pub mod provenance;
pub mod read;
pub mod replace;
pub mod resolved;
pub mod run;
pub mod schema;
pub mod shard;
pub mod tables;
