//! Coverage-free, seeded random mutation of text inputs: the bounded fuzz runs
//! of `cargo test` on the stable toolchain (`ident/tests/identifier/log_malformed.rs`,
//! `tests/cli/params_malformed.rs` include this file), alongside the
//! coverage-guided `cargo fuzz` targets of this crate.
//!
//! Each execution takes a seed input, applies one to eight mutations (byte
//! flips, insertions and deletions, tokens the readers treat specially, line
//! swaps and duplications, truncation, splices of another seed) and hands the
//! result to the target. A target that panics has its input printed as a
//! byte-string literal, ready to be kept as a regression test.

use std::fmt;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};

/// Tokens that exercise the readers' special cases: numbers at the edges of
/// `f64`, non-finite spellings, delimiters, quotes, comments, line ends, a
/// byte-order mark, TOML syntax.
const TOKENS: &[&[u8]] = &[
    b"NaN",
    b"nan",
    b"inf",
    b"-inf",
    b"+infinity",
    b"1e308",
    b"1e999",
    b"-0",
    b"4.9e-324",
    b"0x10",
    b"1_000",
    b"18446744073709551616",
    b",",
    b",,",
    b"\"",
    b"\"\"",
    b"#",
    b"\n",
    b"\r\n",
    b"\r",
    b"\t",
    b" ",
    b"\xef\xbb\xbf",
    b"\xff",
    b"\xc3",
    b"\0",
    b"=",
    b" = ",
    b"[",
    b"]",
    b"[[x]]",
    b"'",
    b"'''",
    b"\"\"\"",
    b"{",
    b"}",
    b".",
    b"e",
    b"I0",
    b"J1",
    b"l1",
    b"t",
    b"tau",
    b"theta0",
    b"theta1",
    b"true",
    b"1979-05-27",
    b"\\u0000",
];

/// A small, fast, seeded generator (xorshift64*, Vigna 2016): the runs are
/// reproducible from their seed.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed` (0 is replaced by a fixed non-zero state).
    pub fn new(seed: u64) -> Self {
        Self(if seed == 0 { 0x9e37_79b9_7f4a_7c15 } else { seed })
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// A number in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Inputs handed to the target.
    pub executions: usize,
    /// Inputs the target accepted (returned `true` for).
    pub accepted: usize,
}

impl fmt::Display for Stats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} executions, {} inputs accepted, {} rejected",
            self.executions,
            self.accepted,
            self.executions - self.accepted
        )
    }
}

/// Applies one random mutation to `data`; `seeds` supply splices.
pub fn mutate_once(rng: &mut Rng, data: &mut Vec<u8>, seeds: &[Vec<u8>]) {
    let len = data.len();
    let at = |rng: &mut Rng| if len == 0 { 0 } else { rng.below(len + 1) };
    match rng.below(10) {
        0 if len > 0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        1 if len > 0 => {
            let i = rng.below(len);
            data[i] = rng.next_u64() as u8;
        }
        2 => {
            let i = at(rng);
            data.insert(i, rng.next_u64() as u8);
        }
        3 if len > 0 => {
            let i = rng.below(len);
            let n = 1 + rng.below((len - i).min(16));
            data.drain(i..i + n);
        }
        4 | 5 => {
            let token = TOKENS[rng.below(TOKENS.len())];
            let i = at(rng);
            data.splice(i..i, token.iter().copied());
        }
        6 if len > 0 => {
            // replace a field (bytes between delimiters) with a token
            let i = rng.below(len);
            let end = data[i..].iter().position(|b| matches!(b, b',' | b'\n' | b'=')).map_or(len, |p| i + p);
            let token = TOKENS[rng.below(TOKENS.len())];
            data.splice(i..end, token.iter().copied());
        }
        7 => {
            // swap, duplicate or delete a line
            let mut lines: Vec<Vec<u8>> = data.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            match rng.below(3) {
                0 => lines.swap(a, b),
                1 => {
                    let l = lines[a].clone();
                    lines.insert(b, l);
                }
                _ if lines.len() > 1 => {
                    lines.remove(a);
                }
                _ => {}
            }
            *data = lines.join(&b'\n');
        }
        8 if len > 0 => data.truncate(rng.below(len)),
        _ if !seeds.is_empty() => {
            let other = &seeds[rng.below(seeds.len())];
            let from = if other.is_empty() { 0 } else { rng.below(other.len()) };
            let n = rng.below(other.len() - from + 1).min(64);
            let i = at(rng);
            data.splice(i..i, other[from..from + n].iter().copied());
        }
        _ => data.push(b'\n'),
    }
}

/// Runs `target` on `iterations` mutated inputs derived from `seeds` with the
/// generator seeded by `seed`; the target gets the input and the execution's
/// number and returns whether it accepted the input.
///
/// # Panics
/// Re-raises a panic of the target, after printing the input that caused it.
pub fn run(seed: u64, iterations: usize, seeds: &[Vec<u8>], mut target: impl FnMut(&[u8], usize) -> bool) -> Stats {
    let mut rng = Rng::new(seed);
    let mut stats = Stats::default();
    for round in 0..iterations {
        let mut input = if seeds.is_empty() { Vec::new() } else { seeds[rng.below(seeds.len())].clone() };
        for _ in 0..1 + rng.below(8) {
            mutate_once(&mut rng, &mut input, seeds);
        }
        match catch_unwind(AssertUnwindSafe(|| target(&input, round))) {
            Ok(accepted) => {
                stats.executions += 1;
                stats.accepted += usize::from(accepted);
            }
            Err(panic) => {
                eprintln!("execution {round} (seed {seed:#x}) panicked on b\"{}\"", input.escape_ascii());
                resume_unwind(panic);
            }
        }
    }
    stats
}
