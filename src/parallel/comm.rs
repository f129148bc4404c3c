//! The communicator the engine and the I/O layer talk to: one process
//! (every operation is the identity) or the ranks of an MPI job. Only the
//! few collectives the engine needs are offered, and every one of them
//! gives each rank the same result regardless of how many ranks there
//! are: reductions are min/max/integer sums or exact sums (`ExactSum`),
//! never floating-point sums in a rank-dependent order. Reductions gather
//! every rank's value and fold them in rank order, so each rank computes
//! the same result from the same values.

use super::exact_sum::ExactSum;
#[cfg(feature = "mpi")]
use std::sync::Arc;

#[cfg(feature = "mpi")]
use mpi::{
    collective::{CommunicatorCollectives, Root},
    datatype::{Partition, PartitionMut},
    topology::{Communicator, SimpleCommunicator},
    Count,
};

/// The `rank`th of `size` equal, contiguous shares of `n` items.
pub fn share_of(n: usize, rank: usize, size: usize) -> std::ops::Range<usize> {
    n * rank / size..n * (rank + 1) / size
}

/// What `Comm::exchange` received: every rank's words, in rank order.
pub struct Received {
    words: Vec<u64>,
    /// Where each rank's words start, and the end.
    starts: Vec<usize>,
}

impl Received {
    /// The words from each rank, in rank order.
    pub fn parts(&self) -> impl Iterator<Item = &[u64]> {
        self.starts.windows(2).map(|w| &self.words[w[0]..w[1]])
    }
}

/// A handle on the processes that run one simulation together.
#[derive(Clone)]
pub struct Comm {
    rank: usize,
    size: usize,
    #[cfg(feature = "mpi")]
    world: Option<Arc<SimpleCommunicator>>,
}

impl std::fmt::Debug for Comm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Comm(rank {} of {})", self.rank, self.size)
    }
}

impl Default for Comm {
    fn default() -> Self {
        Comm::serial()
    }
}

impl Comm {
    /// One process: no other rank to talk to.
    pub fn serial() -> Self {
        Comm {
            rank: 0,
            size: 1,
            #[cfg(feature = "mpi")]
            world: None,
        }
    }

    /// The ranks of an MPI job.
    #[cfg(feature = "mpi")]
    pub fn world(world: SimpleCommunicator) -> Self {
        Comm {
            rank: world.rank() as usize,
            size: world.size() as usize,
            world: Some(Arc::new(world)),
        }
    }

    pub fn rank(&self) -> usize {
        self.rank
    }

    pub fn size(&self) -> usize {
        self.size
    }

    /// Whether this rank speaks for the job (logs, renames, prints).
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    pub fn is_distributed(&self) -> bool {
        self.size > 1
    }

    /// Every rank's error made one: `None` when no rank passes one,
    /// otherwise the lowest failing rank and its error, on every rank.
    pub fn first_error(&self, mine: Option<String>) -> Option<(usize, String)> {
        if !self.is_distributed() {
            return mine.map(|e| (0, e));
        }
        let me = self.rank as u64;
        let first = self.min_u64(if mine.is_some() { me } else { u64::MAX });
        if first == u64::MAX {
            return None;
        }
        let text = if first == me {
            mine.unwrap_or_default()
        } else {
            String::new()
        };
        Some((first as usize, self.broadcast_text(first as usize, &text)))
    }

    /// This rank's equal, contiguous share of `n` items in rank order.
    pub fn share(&self, n: usize) -> std::ops::Range<usize> {
        share_of(n, self.rank, self.size)
    }

    #[cfg(feature = "mpi")]
    fn mpi(&self) -> Option<&SimpleCommunicator> {
        self.world.as_deref().filter(|_| self.size > 1)
    }

    /// The MPI communicator, for collective HDF5.
    #[cfg(feature = "mpi")]
    pub fn raw(&self) -> Option<&SimpleCommunicator> {
        self.mpi()
    }

    /// The largest of every rank's `x`.
    pub fn max_f64(&self, x: f64) -> f64 {
        if !self.is_distributed() {
            return x;
        }
        self.all_gather_f64(&[x]).into_iter().fold(f64::NEG_INFINITY, f64::max)
    }

    pub fn min_f64(&self, x: f64) -> f64 {
        if !self.is_distributed() {
            return x;
        }
        self.all_gather_f64(&[x]).into_iter().fold(f64::INFINITY, f64::min)
    }

    pub fn max_u64(&self, x: u64) -> u64 {
        self.all_gather_u64(&[x]).into_iter().max().unwrap_or(x)
    }

    pub fn min_u64(&self, x: u64) -> u64 {
        self.all_gather_u64(&[x]).into_iter().min().unwrap_or(x)
    }

    pub fn sum_u64(&self, x: u64) -> u64 {
        self.all_gather_u64(&[x]).into_iter().sum()
    }

    /// Whether any rank says yes.
    pub fn any(&self, yes: bool) -> bool {
        self.max_u64(u64::from(yes)) > 0
    }

    /// The exact sum of every rank's accumulator, rounded once: the same
    /// bits as one process summing all the terms.
    pub fn exact_sum(&self, mut s: ExactSum) -> f64 {
        if self.size > 1 {
            let words = s.to_words();
            let all = self.all_gather_u64(&words);
            let mut total = ExactSum::default();
            for part in all.chunks_exact(words.len()) {
                total.merge(&ExactSum::from_words(part));
            }
            s = total;
        }
        s.value()
    }

    /// Every rank's `values` (the same count on every rank), rank by rank.
    pub fn all_gather_u64(&self, values: &[u64]) -> Vec<u64> {
        #[cfg(feature = "mpi")]
        if let Some(w) = self.mpi() {
            let mut out = vec![0u64; values.len() * self.size];
            w.all_gather_into(values, &mut out[..]);
            return out;
        }
        values.to_vec()
    }

    pub fn all_gather_f64(&self, values: &[f64]) -> Vec<f64> {
        let bits: Vec<u64> = values.iter().map(|x| x.to_bits()).collect();
        self.all_gather_u64(&bits).into_iter().map(f64::from_bits).collect()
    }

    /// Σ of `n` over the ranks before this one.
    pub fn offset(&self, n: u64) -> u64 {
        self.all_gather_u64(&[n])[..self.rank].iter().sum()
    }

    /// Sends `send[q]` to rank q and returns what each rank sent here.
    /// Words are moved bit for bit. `send` is consumed as it is packed, so
    /// at most the packed and the received words are held at once.
    pub fn exchange(&self, send: Vec<Vec<u64>>) -> Received {
        debug_assert_eq!(send.len(), self.size);
        #[cfg(feature = "mpi")]
        if let Some(w) = self.mpi() {
            let counts: Vec<Count> = send.iter().map(|s| count(s.len())).collect();
            let mut incoming = vec![0 as Count; self.size];
            w.all_to_all_into(&counts[..], &mut incoming[..]);
            let displs = |c: &[Count]| -> Vec<Count> {
                c.iter()
                    .scan(0 as Count, |at, &n| {
                        let d = *at;
                        *at += n;
                        Some(d)
                    })
                    .collect()
            };
            let mut flat = Vec::with_capacity(send.iter().map(Vec::len).sum());
            for part in send {
                flat.extend_from_slice(&part);
            }
            let mut words = vec![0u64; incoming.iter().map(|&c| c as usize).sum()];
            let rd = displs(&incoming);
            {
                let sd = displs(&counts);
                let s = Partition::new(&flat[..], &counts[..], &sd[..]);
                let mut r = PartitionMut::new(&mut words[..], &incoming[..], &rd[..]);
                w.all_to_all_varcount_into(&s, &mut r);
            }
            let mut starts: Vec<usize> = rd.iter().map(|&d| d as usize).collect();
            starts.push(words.len());
            return Received { words, starts };
        }
        let words = send.into_iter().next().unwrap_or_default();
        Received {
            starts: vec![0, words.len()],
            words,
        }
    }

    /// `text` as rank `root` has it, on every rank.
    pub fn broadcast_text(&self, root: usize, text: &str) -> String {
        #[cfg(not(feature = "mpi"))]
        let _ = root;
        #[cfg(feature = "mpi")]
        if let Some(w) = self.mpi() {
            let mut len = text.len() as u64;
            w.process_at_rank(root as i32).broadcast_into(&mut len);
            let mut bytes = if self.rank == root {
                text.as_bytes().to_vec()
            } else {
                vec![0u8; len as usize]
            };
            w.process_at_rank(root as i32).broadcast_into(&mut bytes[..]);
            return String::from_utf8_lossy(&bytes).into_owned();
        }
        text.to_string()
    }

    /// Waits for every rank.
    pub fn barrier(&self) {
        #[cfg(feature = "mpi")]
        if let Some(w) = self.mpi() {
            w.barrier();
        }
    }

    /// Ends the whole job at once (every rank), with `code` as the status.
    pub fn abort(&self, code: i32) -> ! {
        #[cfg(feature = "mpi")]
        if let Some(w) = self.mpi() {
            w.abort(code);
        }
        std::process::exit(code)
    }
}

#[cfg(feature = "mpi")]
fn count(n: usize) -> Count {
    Count::try_from(n).expect("an exchange of more than 2^31 words between two ranks")
}
