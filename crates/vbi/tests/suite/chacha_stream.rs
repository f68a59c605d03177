//! vbi's own ChaCha8 ([`vbi::road::ChaCha8`], the stream of [`sample_rng`]) against
//! the generator it replaces, `rand_chacha::ChaCha8Rng` 0.10 seeded by
//! `seed_from_u64(seed)` with `set_stream(sample)`: every word, every normal draw
//! bit for bit. (The block function itself is checked against RFC 8439 §2.3.2 and a
//! published ChaCha8 vector in the unit tests of `road::chacha`.)

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Open01, StandardNormal};
use vbi::road::{ChaCha8, sample_rng};

/// Seeds: small, large, all bits, a high bit.
const SEEDS: [u64; 9] = [0, 1, 2, 7, 42, 0xdead_beef, 12_345_678_901_234_567, 1 << 63, u64::MAX];

/// Streams (sample indices), including both sides of the 32-bit word boundary.
const STREAMS: [u64; 9] = [0, 1, 2, 3, 255, 1000, (1 << 32) - 1, 1 << 32, u64::MAX];

fn reference(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

#[test]
fn next_u64_matches_rand_chacha_over_seeds_and_streams() {
    // 81 streams × 16 000 draws ≈ 1.3·10⁶ u64.
    for seed in SEEDS {
        for stream in STREAMS {
            let (mut ours, mut theirs) = (sample_rng(seed, stream), reference(seed, stream));
            for draw in 0..16_000 {
                assert_eq!(ours.next_u64(), theirs.next_u64(), "seed {seed} stream {stream} draw {draw}");
            }
        }
    }
}

#[test]
fn mixed_u32_u64_and_bytes_match_rand_chacha() {
    // Word-by-word, word pairs at odd offsets (across block and buffer boundaries) and
    // byte fills of every length up to 67: 10⁶ calls in all.
    let mut choice: u64 = 0x9e37_79b9_7f4a_7c15;
    for seed in [3u64, 99, u64::MAX - 1] {
        for stream in [0u64, 17, 1 << 40] {
            let (mut ours, mut theirs) = (sample_rng(seed, stream), reference(seed, stream));
            for call in 0..111_112 {
                choice = choice.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                match choice >> 62 {
                    0 | 1 => assert_eq!(ours.next_u32(), theirs.next_u32(), "call {call}"),
                    2 => assert_eq!(ours.next_u64(), theirs.next_u64(), "call {call}"),
                    _ => {
                        let length = ((choice >> 32) % 68) as usize;
                        let (mut a, mut b) = (vec![0u8; length], vec![0u8; length]);
                        ours.fill_bytes(&mut a);
                        theirs.fill_bytes(&mut b);
                        assert_eq!(a, b, "call {call} ({length} bytes)");
                    }
                }
            }
        }
    }
}

#[test]
fn normal_and_uniform_draws_match_rand_chacha_bit_for_bit() {
    // 81 streams × 13 000 normal draws ≈ 1.05·10⁶, plus the uniform draws of the
    // ziggurat's slow paths (`random::<f64>`, `Open01`) between them.
    for seed in SEEDS {
        for stream in STREAMS {
            let (mut ours, mut theirs) = (sample_rng(seed, stream), reference(seed, stream));
            for draw in 0..13_000 {
                let (a, b): (f64, f64) = (ours.sample(StandardNormal), theirs.sample(StandardNormal));
                assert_eq!(a.to_bits(), b.to_bits(), "seed {seed} stream {stream} draw {draw}");
                if draw % 1000 == 999 {
                    assert_eq!(ours.random::<f64>().to_bits(), theirs.random::<f64>().to_bits());
                    let (a, b): (f64, f64) = (ours.sample(Open01), theirs.sample(Open01));
                    assert_eq!(a.to_bits(), b.to_bits());
                }
            }
        }
    }
}

#[test]
fn set_stream_mid_stream_keeps_the_word_position_like_rand_chacha() {
    for words_before in 0..300usize {
        let mut ours = ChaCha8::seed_from_u64(11);
        let mut theirs = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..words_before {
            assert_eq!(ours.next_u32(), theirs.next_u32());
        }
        ours.set_stream(5);
        theirs.set_stream(5);
        assert_eq!(ours.word_position(), theirs.get_word_pos(), "after {words_before} words");
        assert_eq!(ours.stream(), theirs.get_stream());
        for _ in 0..200 {
            assert_eq!(ours.next_u64(), theirs.next_u64(), "after {words_before} words");
        }
        assert_eq!(ours.word_position(), theirs.get_word_pos());
    }
}

#[test]
fn from_seed_matches_rand_chacha() {
    let mut seed = [0u8; 32];
    for (i, byte) in seed.iter_mut().enumerate() {
        *byte = (i as u8).wrapping_mul(37).wrapping_add(5);
    }
    let (mut ours, mut theirs) = (ChaCha8::from_seed(seed), ChaCha8Rng::from_seed(seed));
    for _ in 0..10_000 {
        assert_eq!(ours.next_u64(), theirs.next_u64());
    }
}
