//! A small multiply-rotate hasher (the Fx idea) for the integer keys of the searches: std's
//! SipHash is DoS-resistant and several times slower, which the searches do not need.

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

#[derive(Default, Clone, Copy)]
pub struct FxHasher {
    hash: u64,
}

const SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FxHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(SEED);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut buf = [0u8; 8];
            buf[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(buf));
        }
    }
    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64)
    }
    #[inline]
    fn write_u16(&mut self, i: u16) {
        self.add(i as u64)
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64)
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i)
    }
    #[inline]
    fn write_u128(&mut self, i: u128) {
        self.add(i as u64);
        self.add((i >> 64) as u64);
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64)
    }
    #[inline]
    fn finish(&self) -> u64 {
        // fold the high bits down: hashbrown takes its control bits from the top
        self.hash ^ (self.hash >> 29)
    }
}

pub type FxBuild = BuildHasherDefault<FxHasher>;
pub type FxMap<K, V> = HashMap<K, V, FxBuild>;
pub type FxSet<K> = HashSet<K, FxBuild>;

/// (v, t) as one key: vertices below 2^22 (4,194,304 > MAX_VERTICES), times below 2^20 (> MAX_HORIZON).
#[inline]
pub fn vt(v: u32, t: u32) -> u64 {
    ((v as u64) << 20) | t as u64
}

/// (u, v, t) as one key, the same widths.
#[inline]
pub fn uvt(u: u32, v: u32, t: u32) -> u64 {
    ((u as u64) << 42) | ((v as u64) << 20) | t as u64
}

/// (u, v) as one key.
#[inline]
pub fn uv(u: u32, v: u32) -> u64 {
    ((u as u64) << 32) | v as u64
}
