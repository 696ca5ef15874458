//! Packed bitsets over atom or variable indices.

#[inline]
pub fn words_for(bits: usize) -> usize {
    bits.div_ceil(64).max(1)
}

#[inline]
pub fn set(words: &mut [u64], i: usize) {
    words[i / 64] |= 1u64 << (i % 64);
}

#[inline]
pub fn get(words: &[u64], i: usize) -> bool {
    words[i / 64] >> (i % 64) & 1 == 1
}

pub fn from_indices(n_words: usize, idx: impl IntoIterator<Item = usize>) -> Vec<u64> {
    let mut w = vec![0u64; n_words];
    for i in idx {
        set(&mut w, i);
    }
    w
}

pub fn ones(words: &[u64]) -> impl Iterator<Item = usize> + '_ {
    words.iter().enumerate().flat_map(|(wi, &w)| {
        let mut w = w;
        std::iter::from_fn(move || {
            if w == 0 {
                return None;
            }
            let b = w.trailing_zeros() as usize;
            w &= w - 1;
            Some(wi * 64 + b)
        })
    })
}

/// Whether `s` holds every bit of `pos` and none of `neg`: a conjunction of literals.
#[inline]
pub fn holds(s: &[u64], pos: &[u64], neg: &[u64]) -> bool {
    s.iter()
        .zip(pos)
        .zip(neg)
        .all(|((w, p), n)| w & p == *p && w & n == 0)
}

#[inline]
pub fn count(words: &[u64]) -> u32 {
    words.iter().map(|w| w.count_ones()).sum()
}

/// `|a Δ b|`, stopping early once it reaches `stop`.
#[inline]
pub fn distance_capped(a: &[u64], b: &[u64], stop: u32) -> u32 {
    let mut d = 0;
    for (x, y) in a.iter().zip(b) {
        d += (x ^ y).count_ones();
        if d >= stop {
            return d;
        }
    }
    d
}

#[inline]
pub fn distance(a: &[u64], b: &[u64]) -> u32 {
    a.iter().zip(b).map(|(x, y)| (x ^ y).count_ones()).sum()
}

/// A xorshift64 sequence from `seed` (not 0): the unit tests' random states and masks.
#[cfg(test)]
pub fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}
