//! The named, portable random streams of a run (`rand_chacha::ChaCha8Rng`, version pinned in
//! `Cargo.toml`), one per (seed, agent) and one for the attacker, so that the same seed gives the
//! same attempt times whatever the attack does (the paper's figures rely on this).
//!
//! ```text
//! agent i (0-based):  ChaCha8Rng::seed_from_u64(seed), stream i + 1      (Def:Communication)
//! attacker:           ChaCha8Rng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15), stream 0
//! U = u / 2^53,       u = next_u64() >> 11   (an exact dyadic in [0, 1))
//! ```
//! The sampling API takes any [`rand::RngCore`], so tests can feed other generators; the
//! value-stability test in `tests/determinism.rs` pins the sequences. Large systems keep each
//! agent's stream as one block and a position ([`BlockStream`], with [`chacha8_block`] and the
//! shared [`agent_key`]): the same words, tested against `rand_chacha`, in 80 bytes instead of
//! `ChaCha8Rng`'s 320.
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The generator behind every random stream of a run.
pub type StreamRng = ChaCha8Rng;

/// The generator of agent `agent` (0-based) for `seed`.
pub fn agent_rng(seed: u64, agent: usize) -> StreamRng {
    let mut rng = StreamRng::seed_from_u64(seed);
    rng.set_stream(agent as u64 + 1);
    rng
}

/// The generators of agents 0, 1, …, n − 1 for `seed`: [`agent_rng`] of each, from one
/// `seed_from_u64(seed)` copied and moved to each agent's stream (a fresh generator holds no
/// output yet, so the copy is the state `agent_rng` builds; at 10⁶ agents the seeding had been
/// a tenth of a run's set-up).
pub fn agent_rngs(seed: u64, n: usize) -> Vec<StreamRng> {
    let fresh = StreamRng::seed_from_u64(seed);
    (0..n)
        .map(|agent| {
            let mut rng = fresh.clone();
            rng.set_stream(agent as u64 + 1);
            rng
        })
        .collect()
}

/// The ChaCha key of [`agent_rng`]`(seed, ·)`: the 32 bytes `seed_from_u64(seed)` expands the
/// seed to, as 8 little-endian words (`ChaCha8Rng::get_seed`).
pub fn agent_key(seed: u64) -> [u32; 8] {
    let bytes = StreamRng::seed_from_u64(seed).get_seed();
    std::array::from_fn(|i| {
        u32::from_le_bytes([
            bytes[4 * i],
            bytes[4 * i + 1],
            bytes[4 * i + 2],
            bytes[4 * i + 3],
        ])
    })
}

/// ChaCha with 8 rounds (Bernstein 2008), block `counter` of stream `stream` under `key`: the
/// 16 words a `ChaCha8Rng` with that key, set to that stream, yields at word positions
/// 16·counter to 16·counter + 15 (`rand_chacha`'s state is the constants, the key, a 64-bit
/// block counter and the 64-bit stream, in this order).
///
/// ```text
/// x = (c₀ … c₃, k₀ … k₇, counter mod 2³², counter / 2³², stream mod 2³², stream / 2³²)
/// 4 double rounds (columns, then diagonals) of the quarter round; output x + x₀
/// ```
#[inline]
pub fn chacha8_block(key: &[u32; 8], stream: u64, counter: u64) -> [u32; 16] {
    let init = initial_rows(key, stream, counter);
    // SAFETY: SSE2, the only target feature `block_sse2` enables, is part of the x86-64
    // baseline: every x86-64 processor has it.
    #[cfg(target_arch = "x86_64")]
    return unsafe { block_sse2(&init) };
    #[cfg(not(target_arch = "x86_64"))]
    return block_rows(&init);
}

/// The block's initial state as four rows of four words: a column round is the quarter round
/// on the rows lane by lane, and a diagonal round the same after rotating rows b, c, d by 1, 2,
/// 3 lanes.
#[inline(always)]
fn initial_rows(key: &[u32; 8], stream: u64, counter: u64) -> [[u32; 4]; 4] {
    [
        [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574],
        [key[0], key[1], key[2], key[3]],
        [key[4], key[5], key[6], key[7]],
        [
            counter as u32,
            (counter >> 32) as u32,
            stream as u32,
            (stream >> 32) as u32,
        ],
    ]
}

/// [`chacha8_block`]'s rounds on the rows, one 128-bit register each (SSE2, part of the x86-64
/// baseline): ≈ 200 instructions a block where the word-by-word form took ≈ 510.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
#[inline]
fn block_sse2(init: &[[u32; 4]; 4]) -> [u32; 16] {
    use core::arch::x86_64::{
        __m128i, _mm_add_epi32, _mm_or_si128, _mm_set_epi32, _mm_shuffle_epi32, _mm_slli_epi32,
        _mm_srli_epi32, _mm_xor_si128,
    };
    #[target_feature(enable = "sse2")]
    #[inline]
    fn row(r: &[u32; 4]) -> __m128i {
        _mm_set_epi32(r[3] as i32, r[2] as i32, r[1] as i32, r[0] as i32)
    }
    /// (x ⊕ y) rotated left by L bits (R = 32 − L) in every lane.
    #[target_feature(enable = "sse2")]
    #[inline]
    fn xor_rot<const L: i32, const R: i32>(x: __m128i, y: __m128i) -> __m128i {
        let z = _mm_xor_si128(x, y);
        _mm_or_si128(_mm_slli_epi32::<L>(z), _mm_srli_epi32::<R>(z))
    }
    #[target_feature(enable = "sse2")]
    #[inline]
    fn quarter(a: &mut __m128i, b: &mut __m128i, c: &mut __m128i, d: &mut __m128i) {
        *a = _mm_add_epi32(*a, *b);
        *d = xor_rot::<16, 16>(*d, *a);
        *c = _mm_add_epi32(*c, *d);
        *b = xor_rot::<12, 20>(*b, *c);
        *a = _mm_add_epi32(*a, *b);
        *d = xor_rot::<8, 24>(*d, *a);
        *c = _mm_add_epi32(*c, *d);
        *b = xor_rot::<7, 25>(*b, *c);
    }
    let x0 = [row(&init[0]), row(&init[1]), row(&init[2]), row(&init[3])];
    let [mut a, mut b, mut c, mut d] = x0;
    for _ in 0..4 {
        quarter(&mut a, &mut b, &mut c, &mut d);
        // Lanes left by 1, 2, 3 (lane i of the result is lane i + k of the row): 0x39 picks
        // lanes (1, 2, 3, 0), 0x4E (2, 3, 0, 1), 0x93 (3, 0, 1, 2).
        (b, c, d) = (
            _mm_shuffle_epi32::<0x39>(b),
            _mm_shuffle_epi32::<0x4E>(c),
            _mm_shuffle_epi32::<0x93>(d),
        );
        quarter(&mut a, &mut b, &mut c, &mut d);
        (b, c, d) = (
            _mm_shuffle_epi32::<0x93>(b),
            _mm_shuffle_epi32::<0x4E>(c),
            _mm_shuffle_epi32::<0x39>(d),
        );
    }
    let mut out = [0u32; 16];
    for (k, (r, r0)) in [a, b, c, d].into_iter().zip(x0).enumerate() {
        // SAFETY: `__m128i` and `[u32; 4]` have the same size (16 bytes), and every bit
        // pattern is a valid `[u32; 4]`; lane i of the register is element i (little endian,
        // as `_mm_set_epi32` filled it).
        let w: [u32; 4] =
            unsafe { core::mem::transmute::<__m128i, [u32; 4]>(_mm_add_epi32(r, r0)) };
        out[4 * k..4 * k + 4].copy_from_slice(&w);
    }
    out
}

/// [`chacha8_block`]'s rounds on the rows in plain integer code (the other architectures'
/// form; on x86-64 the tests compare it with the SSE2 one and `rand_chacha`).
#[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
fn block_rows(init: &[[u32; 4]; 4]) -> [u32; 16] {
    type Row = [u32; 4];
    #[inline(always)]
    fn add(x: Row, y: Row) -> Row {
        std::array::from_fn(|l| x[l].wrapping_add(y[l]))
    }
    #[inline(always)]
    fn xor_rot(x: Row, y: Row, r: u32) -> Row {
        std::array::from_fn(|l| (x[l] ^ y[l]).rotate_left(r))
    }
    #[inline(always)]
    fn lanes_left(x: Row, k: usize) -> Row {
        std::array::from_fn(|l| x[(l + k) % 4])
    }
    #[inline(always)]
    fn quarter(a: &mut Row, b: &mut Row, c: &mut Row, d: &mut Row) {
        *a = add(*a, *b);
        *d = xor_rot(*d, *a, 16);
        *c = add(*c, *d);
        *b = xor_rot(*b, *c, 12);
        *a = add(*a, *b);
        *d = xor_rot(*d, *a, 8);
        *c = add(*c, *d);
        *b = xor_rot(*b, *c, 7);
    }
    let [mut a, mut b, mut c, mut d] = *init;
    for _ in 0..4 {
        // Columns (0, 4, 8, 12) … (3, 7, 11, 15).
        quarter(&mut a, &mut b, &mut c, &mut d);
        // Diagonals (0, 5, 10, 15), (1, 6, 11, 12), (2, 7, 8, 13), (3, 4, 9, 14).
        (b, c, d) = (lanes_left(b, 1), lanes_left(c, 2), lanes_left(d, 3));
        quarter(&mut a, &mut b, &mut c, &mut d);
        (b, c, d) = (lanes_left(b, 3), lanes_left(c, 2), lanes_left(d, 1));
    }
    let rows = [a, b, c, d];
    std::array::from_fn(|w| rows[w / 4][w % 4].wrapping_add(init[w / 4][w % 4]))
}

/// One ChaCha8 stream read as [`agent_rng`]'s is, with one block of it kept instead of
/// `rand_chacha`'s four (64 bytes of output and a position, the key and the stream number
/// given by the caller): 80 bytes where `ChaCha8Rng` takes 320, of which an attempt reads two
/// lines either way.
///
/// The words are the stream's in order (word w is word w mod 16 of block ⌊w/16⌋), and a
/// `next_u64` is two of them, the first the low half, as `rand_core`'s `BlockRng` reads them
/// whatever the position. Positions are `u64`: the first 2⁶⁴ − 1 words of the stream
/// (`ChaCha8Rng`'s has 2⁶⁸; a run draws two words per attempt, fewer than 2⁵⁴ of them).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockStream {
    /// Block `cached − 1` of the stream (none when `cached` = 0).
    block: [u32; 16],
    /// The next word's position.
    pos: u64,
    cached: u64,
}

impl Default for BlockStream {
    fn default() -> Self {
        Self::new()
    }
}

impl BlockStream {
    /// At the stream's start (word 0), nothing computed yet.
    pub fn new() -> Self {
        Self {
            block: [0; 16],
            pos: 0,
            cached: 0,
        }
    }

    /// The word at the current position, moving on by one.
    #[inline(always)]
    fn word(&mut self, key: &[u32; 8], stream: u64) -> u32 {
        let b = self.pos >> 4;
        if self.cached != b + 1 {
            self.block = chacha8_block(key, stream, b);
            self.cached = b + 1;
        }
        let w = self.block[(self.pos & 15) as usize];
        self.pos += 1;
        w
    }

    /// The next 32 bits (`RngCore::next_u32` of the stream).
    #[inline]
    pub fn next_u32(&mut self, key: &[u32; 8], stream: u64) -> u32 {
        self.word(key, stream)
    }

    /// The next 64 bits (`RngCore::next_u64` of the stream: two words, the first the low half).
    #[inline]
    pub fn next_u64(&mut self, key: &[u32; 8], stream: u64) -> u64 {
        let lo = self.word(key, stream);
        let hi = self.word(key, stream);
        u64::from(hi) << 32 | u64::from(lo)
    }

    /// The position of the next word (`ChaCha8Rng::get_word_pos`).
    pub fn word_pos(&self) -> u64 {
        self.pos
    }

    /// Move to word `pos` (`ChaCha8Rng::set_word_pos`): the stream is counter-mode, so this is
    /// the state the draws up to it leave.
    pub fn set_word_pos(&mut self, pos: u64) {
        self.pos = pos;
    }
}

/// A [`BlockStream`] with its key and stream number: an [`RngCore`], so that the sampling
/// functions of this module read it as any generator.
#[derive(Debug)]
pub struct KeyedStream<'a> {
    /// The stream's state.
    pub words: &'a mut BlockStream,
    /// Its key ([`agent_key`]).
    pub key: &'a [u32; 8],
    /// Its number (agent i + 1).
    pub stream: u64,
}

impl RngCore for KeyedStream<'_> {
    #[inline]
    fn next_u32(&mut self) -> u32 {
        self.words.next_u32(self.key, self.stream)
    }
    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.words.next_u64(self.key, self.stream)
    }
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        rand_core::impls::fill_bytes_via_next(self, dst)
    }
}

/// The attacker's own generator for a run seed (independent of the agents' streams).
pub fn attacker_rng(seed: u64) -> StreamRng {
    let mut rng = StreamRng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15);
    rng.set_stream(0);
    rng
}

/// The next 53-bit uniform integer u of a stream (U = u / 2^53 ∈ [0, 1)).
#[inline]
pub fn next_u53<R: RngCore + ?Sized>(rng: &mut R) -> u64 {
    rng.next_u64() >> 11
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`BlockStream`] with [`agent_key`] is [`agent_rng`]: the same words for several seeds and
    /// agents (stream i + 1), through `next_u64`, `next_u32` at odd positions, across many
    /// blocks (and `rand_chacha`'s 4-block buffers), and after moving the position both ways.
    #[test]
    fn block_streams_are_the_agents_generators() {
        for seed in [0, 1, 2, 7, 42, u64::MAX] {
            let key = agent_key(seed);
            for agent in [0usize, 1, 5, 63, 1 << 20, usize::MAX - 1] {
                let stream = agent as u64 + 1;
                let mut rng = agent_rng(seed, agent);
                let mut own = BlockStream::new();
                for k in 0..300u32 {
                    if k % 37 == 5 {
                        assert_eq!(
                            own.next_u32(&key, stream),
                            rng.next_u32(),
                            "{seed} {agent} {k}"
                        );
                    }
                    assert_eq!(
                        own.next_u64(&key, stream),
                        rng.next_u64(),
                        "{seed} {agent} {k}"
                    );
                    assert_eq!(u128::from(own.word_pos()), rng.get_word_pos());
                }
                for pos in [
                    3u64,
                    1000,
                    15,
                    16,
                    17,
                    63,
                    64,
                    65,
                    1 << 40,
                    (1 << 54) + 7,
                    2,
                ] {
                    own.set_word_pos(pos);
                    rng.set_word_pos(u128::from(pos));
                    for _ in 0..20 {
                        assert_eq!(
                            own.next_u64(&key, stream),
                            rng.next_u64(),
                            "{seed} {agent} {pos}"
                        );
                    }
                }
            }
        }
    }

    /// The block function is the generator's output block by block (words 16c … 16c + 15 of
    /// the stream), and the stream number and the counter's high word both enter it.
    #[test]
    fn block_function_is_rand_chachas() {
        let key = agent_key(9);
        let mut rng = agent_rng(9, 2);
        let words: Vec<u32> = (0..48).map(|_| rng.next_u32()).collect();
        for c in 0..3u64 {
            assert_eq!(
                &chacha8_block(&key, 3, c)[..],
                &words[16 * c as usize..16 * (c as usize + 1)]
            );
        }
        assert_ne!(chacha8_block(&key, 3, 0), chacha8_block(&key, 4, 0));
        assert_ne!(chacha8_block(&key, 3, 0), chacha8_block(&key, 3, 1 << 32));
    }

    /// The two forms of the block function (SSE2 registers on x86-64, plain integers
    /// elsewhere) give the same words, on keys, streams and counters spread over their ranges.
    #[test]
    fn both_forms_of_the_block_function_agree() {
        let mut rng = agent_rng(17, 0);
        for _ in 0..2000 {
            let key: [u32; 8] = std::array::from_fn(|_| rng.next_u32());
            let (stream, counter) = (rng.next_u64(), rng.next_u64() >> (rng.next_u32() % 64));
            let init = initial_rows(&key, stream, counter);
            assert_eq!(chacha8_block(&key, stream, counter), block_rows(&init));
        }
    }

    /// Every agent's generator from the shared copy is the one seeded on its own: the same
    /// state (seed, stream, position) and the same outputs, for several seeds and agents.
    #[test]
    fn agent_rngs_are_the_agents_own_generators() {
        for seed in [0, 1, 7, u64::MAX] {
            let all = agent_rngs(seed, 70);
            assert_eq!(all.len(), 70);
            for (i, mut rng) in all.into_iter().enumerate() {
                let mut own = agent_rng(seed, i);
                assert_eq!(rng, own, "seed {seed} agent {i}");
                for _ in 0..40 {
                    assert_eq!(rng.next_u64(), own.next_u64(), "seed {seed} agent {i}");
                }
            }
        }
        assert!(agent_rngs(3, 0).is_empty());
    }
}
