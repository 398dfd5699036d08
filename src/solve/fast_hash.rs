//! A fast, deterministic hasher for the residual tables (merging and residual keys).
//!
//! Takes the words a `Hash` implementation writes and produces a 64-bit hash by the
//! multiply-add scheme of rustc's `FxHasher` (rustc-hash 2), finished by a rotation so the
//! high bits hashbrown uses for its control bytes are mixed too. It is several times
//! cheaper than the standard SipHash on the short keys hashed here by the million. Not
//! resistant to chosen collisions: a collision only costs a comparison, never a wrong
//! merge, since every table compares full keys.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

const K: u64 = 0xf135_7aea_2e62_a9c5;

#[derive(Debug, Default, Clone, Copy)]
pub struct FastHasher(u64);

impl FastHasher {
    fn add(&mut self, word: u64) {
        self.0 = self.0.wrapping_add(word).wrapping_mul(K);
    }
}

impl Hasher for FastHasher {
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            let mut w = [0u8; 8];
            w.copy_from_slice(c);
            self.add(u64::from_le_bytes(w));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut w = [0u8; 8];
            w[..rest.len()].copy_from_slice(rest);
            // The length keeps "ab" and "ab\0" apart.
            self.add(u64::from_le_bytes(w) ^ ((rest.len() as u64) << 56));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64);
    }
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0.rotate_left(26)
    }
}

/// A `HashMap` with [`FastHasher`].
pub type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::Hash;

    fn hash(v: impl Hash) -> u64 {
        let mut h = FastHasher::default();
        v.hash(&mut h);
        h.finish()
    }

    #[test]
    fn different_keys_hash_differently_and_equal_ones_equally() {
        assert_eq!(hash([1u64, 2, 3]), hash([1u64, 2, 3]));
        assert_ne!(hash([1u64, 2, 3]), hash([1u64, 3, 2]));
        assert_ne!(hash(&b"ab"[..]), hash(&b"ab\0"[..]));
        let mut m: FastMap<Box<[u64]>, usize> = FastMap::default();
        m.insert(vec![7, 8].into(), 1);
        assert_eq!(m.get(&[7u64, 8][..]), Some(&1));
        assert_eq!(m.get(&[8u64, 7][..]), None);
    }
}
