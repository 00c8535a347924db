//! A shard of a study, `--shard I/N`: which cases it runs, and the prefix that names its
//! part files so that shards write the same output directory side by side.

/// `--shard I/N`: the cases with `index mod N = I`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let bad = || ShardError(text.to_string());
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    pub fn contains(&self, case_index: usize) -> bool {
        case_index % self.count == self.index
    }

    /// The name prefix of a shard's part files.
    pub fn part_prefix(self) -> String {
        format!("part-s{:04}of{:04}-", self.index, self.count)
    }
}

/// A `--shard` that is not `I/N` with 0 ≤ I < N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--shard {0}: expected I/N with 0 ≤ I < N, e.g. 0/4")]
pub struct ShardError(pub String);
