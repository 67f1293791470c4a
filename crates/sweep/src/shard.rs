//! Shards: `K/N` runs the points whose number leaves K when divided by N.
//!
//! Dealing the points out round-robin, rather than in N blocks, gives every
//! shard a share of each region of the sweep, so the shards of a sweep whose
//! cost grows along an axis (deeper pyramids) take about equally long. The rule
//! depends on nothing but K, N and the point's number, so N array tasks of a
//! batch system cover every point exactly once.

use std::fmt;
use std::str::FromStr;

use crate::error::Error;

/// Shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 0.
    pub index: usize,
    /// N, at least 1.
    pub count: usize,
}

impl Shard {
    /// The whole sweep: `0/1`.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Whether point `point` is in the shard.
    pub fn contains(&self, point: usize) -> bool {
        point % self.count == self.index
    }

    /// The shard's points of a sweep of `points`, in order.
    pub fn points(&self, points: usize) -> impl Iterator<Item = usize> + use<> {
        (self.index..points).step_by(self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = Error;

    fn from_str(text: &str) -> Result<Shard, Error> {
        let bad = |message: &str| Error::BadShard {
            text: text.to_string(),
            message: message.to_string(),
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, such as 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k >= n {
            return Err(bad("K must be below N (shards are numbered from 0)"));
        }
        Ok(Shard { index: k, count: n })
    }
}
