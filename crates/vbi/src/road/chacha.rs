//! vbi's own ChaCha8 generator: the random stream of every Monte Carlo sample.
//!
//! The block function is the ChaCha of D. J. Bernstein ("ChaCha, a variant of
//! Salsa20", 2008) with 8 rounds (4 double rounds), as specified for 20 rounds in
//! RFC 8439 §2.1–2.3: the state is 16 little-endian 32-bit words
//!
//! ```text
//!   c0  c1  c2  c3        c = "expand 32-byte k"
//!   k0  k1  k2  k3        k = the 256-bit key (the seed's 32 bytes, little-endian)
//!   k4  k5  k6  k7
//!   n0  n1  s0  s1        n = 64-bit block counter, s = 64-bit stream number
//! ```
//!
//! and a block's 16 output words are the state after the rounds plus the state
//! before them. Words 12–15 are laid out as in the original ChaCha (64-bit counter,
//! 64-bit nonce) rather than RFC 8439's 32-bit counter and 96-bit nonce.
//!
//! The stream is that of `rand_chacha::ChaCha8Rng` 0.10 bit for bit (the tests
//! compare them): [`SeedableRng::seed_from_u64`] expands the seed to the key
//! (rand_core's PCG32 expansion, the trait's default), the counter starts at 0,
//! [`ChaCha8::set_stream`] sets words 14–15, and the blocks' words are handed out
//! in order: `next_u32` one word, `next_u64` two consecutive words (the first in the
//! low half), `fill_bytes` whole words little-endian (the unused bytes of a partly
//! used last word are dropped).
//!
//! Speed: one refill computes [`REFILL_BLOCKS`] consecutive blocks, word by word
//! across the blocks (`[u32; REFILL_BLOCKS]` lanes), then stores them in stream order.
//! On a CPU with AVX2 the refill runs as 256-bit instructions (one lane per block,
//! chosen at run time like the other hot loops, [`crate::cpu`]), so a portable build
//! gets it without `target-cpu`; elsewhere the same arithmetic runs as plain Rust.

use rand::rand_core::{Infallible, SeedableRng, TryRng};

/// Blocks computed by one refill (8 × 16 words = 128 words = 512 bytes buffered; with
/// AVX2, each block is one 32-bit lane of the 256-bit vectors).
pub const REFILL_BLOCKS: usize = 8;

/// Words of one ChaCha block.
const BLOCK_WORDS: usize = 16;

/// Double rounds of ChaCha8 (8 rounds: 4 column rounds, 4 diagonal rounds).
const CHACHA8_DOUBLE_ROUNDS: usize = 4;

/// Words buffered by one refill.
const BUFFER_WORDS: usize = REFILL_BLOCKS * BLOCK_WORDS;

/// "expand 32-byte k", state words 0–3 (RFC 8439 §2.3).
const CONSTANTS: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

/// One state word of [`REFILL_BLOCKS`] consecutive blocks (lane `b`: block `first + b`).
type Lanes = [u32; REFILL_BLOCKS];

/// ChaCha with 8 rounds, 64-bit counter and 64-bit stream number: the generator of
/// [`crate::road::sample_rng`], the same stream as `rand_chacha::ChaCha8Rng`.
#[derive(Clone)]
pub struct ChaCha8 {
    /// The key, state words 4–11.
    key: [u32; 8],
    /// The stream number, state words 14–15 (low word first).
    stream: u64,
    /// The counter of the first block the next refill computes (state words 12–13).
    next_block: u64,
    /// The words of the last refill, in stream order (block by block).
    buffer: [u32; BUFFER_WORDS],
    /// The next word of `buffer` to hand out; [`BUFFER_WORDS`] when it is used up.
    position: usize,
}

impl std::fmt::Debug for ChaCha8 {
    /// The stream and the word position (not the key or the buffered words).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChaCha8")
            .field("stream", &self.stream)
            .field("word_position", &self.word_position())
            .finish_non_exhaustive()
    }
}

impl SeedableRng for ChaCha8 {
    /// The 256-bit key, little-endian words.
    type Seed = [u8; 32];

    /// Stream 0, counter 0.
    fn from_seed(seed: Self::Seed) -> Self {
        let mut key = [0u32; 8];
        for (word, bytes) in key.iter_mut().zip(seed.chunks_exact(4)) {
            *word = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
        }
        ChaCha8 { key, stream: 0, next_block: 0, buffer: [0; BUFFER_WORDS], position: BUFFER_WORDS }
    }
}

impl ChaCha8 {
    /// Switch to stream `stream`, keeping the word position: the next word is the one
    /// the new stream has at the position the old one had reached.
    pub fn set_stream(&mut self, stream: u64) {
        let word_position = self.word_position();
        self.stream = stream;
        self.seek_word(word_position);
    }

    /// The stream number (state words 14–15).
    pub fn stream(&self) -> u64 {
        self.stream
    }

    /// Words handed out so far in this stream (the next word's index), counting from
    /// block 0.
    pub fn word_position(&self) -> u128 {
        let buffered_from = self.next_block.wrapping_sub(REFILL_BLOCKS as u64);
        if self.position >= BUFFER_WORDS {
            u128::from(self.next_block) * BLOCK_WORDS as u128
        } else {
            u128::from(buffered_from) * BLOCK_WORDS as u128 + self.position as u128
        }
    }

    /// Continue at word `word_position` of the stream (modulo the 2^64-block period).
    fn seek_word(&mut self, word_position: u128) {
        let block = (word_position / BLOCK_WORDS as u128) as u64;
        let offset = (word_position % BLOCK_WORDS as u128) as usize;
        self.next_block = block;
        self.position = BUFFER_WORDS;
        if offset != 0 {
            self.refill();
            self.position = offset;
        }
    }

    /// The next word of the stream.
    #[inline(always)]
    pub fn next_word(&mut self) -> u32 {
        if self.position >= BUFFER_WORDS {
            self.refill();
        }
        let word = self.buffer[self.position];
        self.position += 1;
        word
    }

    /// The next two words of the stream, the first in the low half.
    #[inline(always)]
    pub fn next_word_pair(&mut self) -> u64 {
        if self.position + 1 < BUFFER_WORDS {
            let low = self.buffer[self.position];
            let high = self.buffer[self.position + 1];
            self.position += 2;
            u64::from(high) << 32 | u64::from(low)
        } else {
            self.next_word_pair_across_refill()
        }
    }

    /// [`Self::next_word_pair`] when the buffer holds fewer than two words (kept out of
    /// line so that the common case stays small enough to inline).
    #[cold]
    #[inline(never)]
    fn next_word_pair_across_refill(&mut self) -> u64 {
        let low = self.next_word();
        let high = self.next_word();
        u64::from(high) << 32 | u64::from(low)
    }

    /// Compute the next [`REFILL_BLOCKS`] blocks into the buffer and start handing
    /// them out.
    #[inline(never)]
    fn refill(&mut self) {
        let initial = refill_input(&self.key, self.next_block, self.stream);
        chacha8_blocks(&initial, &mut self.buffer);
        self.next_block = self.next_block.wrapping_add(REFILL_BLOCKS as u64);
        self.position = 0;
    }
}

/// The input states of blocks `first_block + lane` (lane < [`REFILL_BLOCKS`]) of
/// stream `stream` under `key`, word by word: `result[w][lane]` (RFC 8439 §2.3, with
/// words 12–15 the 64-bit counter and the 64-bit stream, low words first).
fn refill_input(key: &[u32; 8], first_block: u64, stream: u64) -> [Lanes; BLOCK_WORDS] {
    let mut initial = [[0u32; REFILL_BLOCKS]; BLOCK_WORDS];
    for (word, constant) in CONSTANTS.iter().enumerate() {
        initial[word] = [*constant; REFILL_BLOCKS];
    }
    for (i, key_word) in key.iter().enumerate() {
        initial[4 + i] = [*key_word; REFILL_BLOCKS];
    }
    let block = |lane: usize| first_block.wrapping_add(lane as u64);
    initial[12] = std::array::from_fn(|lane| block(lane) as u32);
    initial[13] = std::array::from_fn(|lane| (block(lane) >> 32) as u32);
    initial[14] = [stream as u32; REFILL_BLOCKS];
    initial[15] = [(stream >> 32) as u32; REFILL_BLOCKS];
    initial
}

/// ChaCha8 ([`CHACHA8_DOUBLE_ROUNDS`] double rounds) of the [`REFILL_BLOCKS`] blocks
/// `initial` (`[word][lane]`) into `output` in stream order (block by block), through
/// the AVX-512 or AVX2 twin on a CPU that has it.
fn chacha8_blocks(initial: &[Lanes; BLOCK_WORDS], output: &mut [u32; BUFFER_WORDS]) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::avx512_vl() {
        // SAFETY: the CPU has AVX2, FMA, AVX-512F and AVX-512VL (checked just above).
        unsafe { chacha8_blocks_avx512(initial, output) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above).
        unsafe { chacha8_blocks_avx2_fma(initial, output) };
        return;
    }
    let words = chacha_blocks(initial, CHACHA8_DOUBLE_ROUNDS);
    for (block, out) in output.chunks_exact_mut(BLOCK_WORDS).enumerate() {
        for (word, value) in out.iter_mut().enumerate() {
            *value = words[word][block];
        }
    }
}

/// The quarter round (RFC 8439 §2.1) on vectors `$x[$a]`, `$x[$b]`, `$x[$c]`, `$x[$d]`
/// with the operations of [`avx2`] in scope.
#[cfg(target_arch = "x86_64")]
macro_rules! vector_quarter_round {
    ($x:ident, $a:literal, $b:literal, $c:literal, $d:literal) => {
        $x[$a] = add($x[$a], $x[$b]);
        $x[$d] = rotate_left_16(xor($x[$d], $x[$a]));
        $x[$c] = add($x[$c], $x[$d]);
        $x[$b] = rotate_left_12(xor($x[$b], $x[$c]));
        $x[$a] = add($x[$a], $x[$b]);
        $x[$d] = rotate_left_8(xor($x[$d], $x[$a]));
        $x[$c] = add($x[$c], $x[$d]);
        $x[$b] = rotate_left_7(xor($x[$b], $x[$c]));
    };
}

/// [`chacha8_blocks`] in 256-bit vector instructions (the same bits), the body of
/// its twins: word `w` of the 8 blocks is one vector, each step of a quarter round one
/// instruction (two or three for a rotation without AVX-512), and two 8 × 8
/// transposes put the blocks in stream order. Written with `std::arch` rather than
/// left to the autovectorizer, which splits it into 128-bit and scalar pieces.
#[cfg(target_arch = "x86_64")]
macro_rules! chacha8_blocks_in_vectors {
    ($initial:expr, $output:expr) => {{
        use avx2::{
            add, rotate_left_7, rotate_left_8, rotate_left_12, rotate_left_16, to_lanes, to_vector, transpose, xor,
        };
        let start = [
            to_vector(&$initial[0]),
            to_vector(&$initial[1]),
            to_vector(&$initial[2]),
            to_vector(&$initial[3]),
            to_vector(&$initial[4]),
            to_vector(&$initial[5]),
            to_vector(&$initial[6]),
            to_vector(&$initial[7]),
            to_vector(&$initial[8]),
            to_vector(&$initial[9]),
            to_vector(&$initial[10]),
            to_vector(&$initial[11]),
            to_vector(&$initial[12]),
            to_vector(&$initial[13]),
            to_vector(&$initial[14]),
            to_vector(&$initial[15]),
        ];
        let mut x = start;
        for _ in 0..CHACHA8_DOUBLE_ROUNDS {
            vector_quarter_round!(x, 0, 4, 8, 12);
            vector_quarter_round!(x, 1, 5, 9, 13);
            vector_quarter_round!(x, 2, 6, 10, 14);
            vector_quarter_round!(x, 3, 7, 11, 15);
            vector_quarter_round!(x, 0, 5, 10, 15);
            vector_quarter_round!(x, 1, 6, 11, 12);
            vector_quarter_round!(x, 2, 7, 8, 13);
            vector_quarter_round!(x, 3, 4, 9, 14);
        }
        for word in 0..BLOCK_WORDS {
            x[word] = add(x[word], start[word]);
        }
        // Words 0–7 and 8–15 of block b.
        let low = transpose([x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]]);
        let high = transpose([x[8], x[9], x[10], x[11], x[12], x[13], x[14], x[15]]);
        for (block, out) in $output.chunks_exact_mut(BLOCK_WORDS).enumerate() {
            out[..8].copy_from_slice(&to_lanes(low[block]));
            out[8..].copy_from_slice(&to_lanes(high[block]));
        }
    }};
}

/// [`chacha8_blocks_in_vectors`] compiled for AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn chacha8_blocks_avx2_fma(initial: &[Lanes; BLOCK_WORDS], output: &mut [u32; BUFFER_WORDS]) {
    chacha8_blocks_in_vectors!(initial, output)
}

/// [`chacha8_blocks_in_vectors`] compiled for AVX-512 (F and VL, on 256-bit vectors):
/// a rotation is one instruction and the state stays in the 32 vector registers.
///
/// # Safety
/// The CPU must have AVX2, FMA, AVX-512F and AVX-512VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
unsafe fn chacha8_blocks_avx512(initial: &[Lanes; BLOCK_WORDS], output: &mut [u32; BUFFER_WORDS]) {
    chacha8_blocks_in_vectors!(initial, output)
}

/// The 256-bit operations of [`chacha8_blocks_avx2_fma`] on 8 lanes of `u32`.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Lanes;
    use std::arch::x86_64::{
        __m256i, _mm256_add_epi32, _mm256_extract_epi32, _mm256_or_si256, _mm256_permute2x128_si256, _mm256_setr_epi8,
        _mm256_setr_epi32, _mm256_shuffle_epi8, _mm256_slli_epi32, _mm256_srli_epi32, _mm256_unpackhi_epi32,
        _mm256_unpackhi_epi64, _mm256_unpacklo_epi32, _mm256_unpacklo_epi64, _mm256_xor_si256,
    };

    /// The 8 × 8 transpose: lane `j` of result `i` is lane `i` of `rows[j]`.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn transpose(rows: [__m256i; 8]) -> [__m256i; 8] {
        let [a0, a1, a2, a3, a4, a5, a6, a7] = rows;
        // Pairs: (a0[k], a1[k]) for k = 0, 1 | 4, 5 and 2, 3 | 6, 7.
        let (p01_lo, p01_hi) = (_mm256_unpacklo_epi32(a0, a1), _mm256_unpackhi_epi32(a0, a1));
        let (p23_lo, p23_hi) = (_mm256_unpacklo_epi32(a2, a3), _mm256_unpackhi_epi32(a2, a3));
        let (p45_lo, p45_hi) = (_mm256_unpacklo_epi32(a4, a5), _mm256_unpackhi_epi32(a4, a5));
        let (p67_lo, p67_hi) = (_mm256_unpacklo_epi32(a6, a7), _mm256_unpackhi_epi32(a6, a7));
        // Quads: (a0[k], a1[k], a2[k], a3[k]) for k = 0 | 4, 1 | 5, 2 | 6, 3 | 7.
        let q0123_0 = _mm256_unpacklo_epi64(p01_lo, p23_lo);
        let q0123_1 = _mm256_unpackhi_epi64(p01_lo, p23_lo);
        let q0123_2 = _mm256_unpacklo_epi64(p01_hi, p23_hi);
        let q0123_3 = _mm256_unpackhi_epi64(p01_hi, p23_hi);
        let q4567_0 = _mm256_unpacklo_epi64(p45_lo, p67_lo);
        let q4567_1 = _mm256_unpackhi_epi64(p45_lo, p67_lo);
        let q4567_2 = _mm256_unpacklo_epi64(p45_hi, p67_hi);
        let q4567_3 = _mm256_unpackhi_epi64(p45_hi, p67_hi);
        // Low 128-bit halves give lanes 0–3 of the result, high halves lanes 4–7.
        [
            _mm256_permute2x128_si256::<0x20>(q0123_0, q4567_0),
            _mm256_permute2x128_si256::<0x20>(q0123_1, q4567_1),
            _mm256_permute2x128_si256::<0x20>(q0123_2, q4567_2),
            _mm256_permute2x128_si256::<0x20>(q0123_3, q4567_3),
            _mm256_permute2x128_si256::<0x31>(q0123_0, q4567_0),
            _mm256_permute2x128_si256::<0x31>(q0123_1, q4567_1),
            _mm256_permute2x128_si256::<0x31>(q0123_2, q4567_2),
            _mm256_permute2x128_si256::<0x31>(q0123_3, q4567_3),
        ]
    }

    /// The lanes as one vector (lane 0 lowest).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn to_vector(lanes: &Lanes) -> __m256i {
        let l = lanes.map(|w| w as i32);
        _mm256_setr_epi32(l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7])
    }

    /// The vector's lanes (lane 0 lowest).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn to_lanes(v: __m256i) -> Lanes {
        [
            _mm256_extract_epi32::<0>(v) as u32,
            _mm256_extract_epi32::<1>(v) as u32,
            _mm256_extract_epi32::<2>(v) as u32,
            _mm256_extract_epi32::<3>(v) as u32,
            _mm256_extract_epi32::<4>(v) as u32,
            _mm256_extract_epi32::<5>(v) as u32,
            _mm256_extract_epi32::<6>(v) as u32,
            _mm256_extract_epi32::<7>(v) as u32,
        ]
    }

    /// `a + b` (mod 2³²) lane by lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn add(a: __m256i, b: __m256i) -> __m256i {
        _mm256_add_epi32(a, b)
    }

    /// `a ^ b`.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn xor(a: __m256i, b: __m256i) -> __m256i {
        _mm256_xor_si256(a, b)
    }

    /// Each lane rotated left by 16 bits (a byte shuffle).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn rotate_left_16(v: __m256i) -> __m256i {
        let bytes = _mm256_setr_epi8(
            2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13,
        );
        _mm256_shuffle_epi8(v, bytes)
    }

    /// Each lane rotated left by 8 bits (a byte shuffle).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn rotate_left_8(v: __m256i) -> __m256i {
        let bytes = _mm256_setr_epi8(
            3, 0, 1, 2, 7, 4, 5, 6, 11, 8, 9, 10, 15, 12, 13, 14, 3, 0, 1, 2, 7, 4, 5, 6, 11, 8, 9, 10, 15, 12, 13, 14,
        );
        _mm256_shuffle_epi8(v, bytes)
    }

    /// Each lane rotated left by 12 bits.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn rotate_left_12(v: __m256i) -> __m256i {
        _mm256_or_si256(_mm256_slli_epi32::<12>(v), _mm256_srli_epi32::<20>(v))
    }

    /// Each lane rotated left by 7 bits.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn rotate_left_7(v: __m256i) -> __m256i {
        _mm256_or_si256(_mm256_slli_epi32::<7>(v), _mm256_srli_epi32::<25>(v))
    }
}

impl TryRng for ChaCha8 {
    type Error = Infallible;

    #[inline(always)]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.next_word())
    }

    #[inline(always)]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.next_word_pair())
    }

    fn try_fill_bytes(&mut self, destination: &mut [u8]) -> Result<(), Infallible> {
        for chunk in destination.chunks_mut(4) {
            let bytes = self.next_word().to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
        Ok(())
    }
}

/// The ChaCha block function with `double_rounds` double rounds (RFC 8439 §2.3: 10
/// for ChaCha20; 4 for ChaCha8) of [`REFILL_BLOCKS`] blocks at once, `[word][lane]`:
/// `initial` after the rounds, plus `initial`. Every operation runs across the lanes
/// (one lane per block), which the compiler turns into vector instructions.
#[inline(always)]
fn chacha_blocks(initial: &[Lanes; BLOCK_WORDS], double_rounds: usize) -> [Lanes; BLOCK_WORDS] {
    let mut x = *initial;
    for _ in 0..double_rounds {
        // Column round.
        quarter_round(&mut x, 0, 4, 8, 12);
        quarter_round(&mut x, 1, 5, 9, 13);
        quarter_round(&mut x, 2, 6, 10, 14);
        quarter_round(&mut x, 3, 7, 11, 15);
        // Diagonal round.
        quarter_round(&mut x, 0, 5, 10, 15);
        quarter_round(&mut x, 1, 6, 11, 12);
        quarter_round(&mut x, 2, 7, 8, 13);
        quarter_round(&mut x, 3, 4, 9, 14);
    }
    for (word, start) in x.iter_mut().zip(initial) {
        *word = lanes_add(*word, *start);
    }
    x
}

/// The ChaCha quarter round on words `a`, `b`, `c`, `d` of every lane (RFC 8439 §2.1).
#[inline(always)]
fn quarter_round(x: &mut [Lanes; BLOCK_WORDS], a: usize, b: usize, c: usize, d: usize) {
    x[a] = lanes_add(x[a], x[b]);
    x[d] = lanes_xor_rotate::<16>(x[d], x[a]);
    x[c] = lanes_add(x[c], x[d]);
    x[b] = lanes_xor_rotate::<12>(x[b], x[c]);
    x[a] = lanes_add(x[a], x[b]);
    x[d] = lanes_xor_rotate::<8>(x[d], x[a]);
    x[c] = lanes_add(x[c], x[d]);
    x[b] = lanes_xor_rotate::<7>(x[b], x[c]);
}

/// `a + b` (mod 2³²) lane by lane.
#[inline(always)]
fn lanes_add(a: Lanes, b: Lanes) -> Lanes {
    let mut sum = [0u32; REFILL_BLOCKS];
    for lane in 0..REFILL_BLOCKS {
        sum[lane] = a[lane].wrapping_add(b[lane]);
    }
    sum
}

/// `(a ^ b) <<< BITS` lane by lane.
#[inline(always)]
fn lanes_xor_rotate<const BITS: u32>(a: Lanes, b: Lanes) -> Lanes {
    let mut rotated = [0u32; REFILL_BLOCKS];
    for lane in 0..REFILL_BLOCKS {
        rotated[lane] = (a[lane] ^ b[lane]).rotate_left(BITS);
    }
    rotated
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 8439 §2.3.2: the ChaCha20 block function (10 double rounds) test vector.
    /// Key 00 01 … 1f, block count 1, nonce 00 00 00 09 00 00 00 4a 00 00 00 00: state
    /// words 12–15 = 1, 0x0900_0000, 0x4a00_0000, 0, which in the 64-bit counter /
    /// 64-bit stream layout are counter 0x0900_0000_0000_0001 and stream 0x4a00_0000.
    #[test]
    fn block_function_matches_rfc8439_chacha20_vector() {
        let mut key = [0u32; 8];
        for (i, word) in key.iter_mut().enumerate() {
            let b = 4 * i as u8;
            *word = u32::from_le_bytes([b, b + 1, b + 2, b + 3]);
        }
        let initial = refill_input(&key, 0x0900_0000_0000_0001, 0x4a00_0000);
        let out = chacha_blocks(&initial, 10);
        let expected: [u32; 16] = [
            0xe4e7f110, 0x15593bd1, 0x1fdd0f50, 0xc47120a3, 0xc7f4d1c7, 0x0368c033, 0x9aaa2204, 0x4e6cd4c3, 0x466482d2,
            0x09aa9f07, 0x05d7c214, 0xa2028bd9, 0xd19c12b5, 0xb94e16de, 0xe883d0cb, 0x4e3c50a2,
        ];
        for (w, e) in expected.iter().enumerate() {
            assert_eq!(out[w][0], *e, "word {w}");
        }
    }

    /// ChaCha8 with an all-zero key and nonce, block 0: the first 64 keystream bytes of
    /// test case TC1 (8 rounds) of draft-strombergson-chacha-test-vectors-01.
    #[test]
    fn chacha8_matches_published_zero_key_vector() {
        let expected = "3e00ef2f895f40d67f5bb8e81f09a5a12c840ec3ce9a7f3b181be188ef711a1e\
                        984ce172b9216f419f445367456d5619314a42a3da86b001387bfdb80e0cfe42";
        let mut rng = ChaCha8::from_seed([0; 32]);
        let mut bytes = [0u8; 64];
        rng.try_fill_bytes(&mut bytes).unwrap();
        let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(hex, expected);
    }

    /// The AVX2 and AVX-512 twins give the bits of the portable block function (on a
    /// CPU with them; elsewhere there is nothing to compare).
    #[test]
    fn vector_blocks_match_the_portable_blocks() {
        if !crate::cpu::avx2_fma() {
            return;
        }
        let mut state: u64 = 0x0123_4567_89ab_cdef;
        for _ in 0..1000 {
            let mut key = [0u32; 8];
            for word in key.iter_mut() {
                state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                *word = (state >> 32) as u32;
            }
            // Counters near 2³² and 2⁶⁴ as well, where the high word carries.
            let first_block = match state >> 62 {
                0 => state >> 40,
                1 => (1 << 32) - 3,
                2 => u64::MAX - 2,
                _ => state,
            };
            let initial = refill_input(&key, first_block, state.rotate_left(17));
            let words = chacha_blocks(&initial, CHACHA8_DOUBLE_ROUNDS);
            let mut portable = [0u32; BUFFER_WORDS];
            for (block, out) in portable.chunks_exact_mut(BLOCK_WORDS).enumerate() {
                for (word, value) in out.iter_mut().enumerate() {
                    *value = words[word][block];
                }
            }
            let mut twin = [0u32; BUFFER_WORDS];
            // SAFETY: the CPU has AVX2 and FMA (checked above).
            unsafe { chacha8_blocks_avx2_fma(&initial, &mut twin) };
            assert_eq!(twin, portable);
            if crate::cpu::avx512_vl() {
                let mut twin = [0u32; BUFFER_WORDS];
                // SAFETY: the CPU has AVX2, FMA, AVX-512F and AVX-512VL (checked just above).
                unsafe { chacha8_blocks_avx512(&initial, &mut twin) };
                assert_eq!(twin, portable);
            }
        }
    }
}
