//! The state store: packed states kept once each, in insertion order.
//!
//! States live in an arena of fixed-size chunks (no doubling, so no buffer twice the size it
//! needs and no copy of the old one while the new one fills), each state in as many bytes as
//! its packed bits need (3 for a 24-bit state), read back with unaligned word loads. An
//! open-addressing table finds them: linear probing over 32-bit slots, each holding a state's
//! id plus one and, in the bits the ids of this table size leave free, a tag taken from the
//! hash bits the home slot does not use, so that a probe reads the arena only when the tags
//! match. Sixteen slots fill one cache line, so a probe that finds its state touches two lines:
//! the slots and the arena. The table grows by half at 4/5 load. A state of `b` packed bits then costs `⌈b/8⌉` bytes in the
//! arena and 5 to 7.5 in the table.

use super::codec::Codec;
use std::sync::Arc;

/// States per arena chunk once chunks stop doubling. The first holds 64 states, so that the
/// many small searches (a paper pair's Elevator model has a few dozen states) hold little more
/// than their states.
const CHUNK_STATES_LOG: u32 = 14;
const FIRST_CHUNK_LOG: u32 = 6;
/// The table grows when more than 4/5 of its slots hold states.
const MAX_LOAD: (usize, usize) = (4, 5);
const LANES: usize = 16;
const PAD: usize = 8;

/// Sixteen slots in one cache line. A slot is 0 when empty, else `tag << id_bits | (id + 1)`.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Group {
    slots: [u32; LANES],
}

const EMPTY_GROUP: Group = Group { slots: [0; LANES] };

/// How a table of a given size splits its slots' 32 bits between the id and the tag.
#[derive(Clone, Copy)]
struct SlotBits {
    id_bits: u32,
    id_mask: u32,
}

impl SlotBits {
    /// Ids plus one run up to the number of slots (the table is never full), so they need the
    /// bits of `slots`; the rest hold the tag.
    fn for_slots(slots: usize) -> SlotBits {
        let id_bits = (usize::BITS - slots.leading_zeros()).min(32);
        let id_mask = if id_bits == 32 {
            u32::MAX
        } else {
            (1 << id_bits) - 1
        };
        SlotBits { id_bits, id_mask }
    }

    #[inline]
    fn tag(self, h: u64) -> u32 {
        // The home slot comes from the hash's high bits; the tag from its low ones.
        if self.id_bits == 32 {
            0
        } else {
            (h as u32) << self.id_bits
        }
    }

    #[inline]
    fn slot(self, h: u64, id: usize) -> u32 {
        self.tag(h) | (id as u32 + 1)
    }

    #[inline]
    fn id(self, slot: u32) -> u32 {
        (slot & self.id_mask) - 1
    }
}

pub struct StateStore {
    codec: Arc<Codec>,
    /// Words per packed state.
    words: usize,
    /// Bytes per state in the arena: the packed bits, rounded up to bytes.
    state_bytes: usize,
    /// The bits of a state's last packed word that the arena keeps (the others are 0).
    last_mask: u64,
    /// Each chunk ends in [`PAD`] spare bytes, so that a word load at a state's last word
    /// stays inside it.
    chunks: Vec<Vec<u8>>,
    len: usize,
    table: Vec<Group>,
    /// Slots in the table (16 per group).
    slots: usize,
    bits: SlotBits,
    /// Scratch for packing the state being inserted, and a batch's hashes.
    scratch: Vec<u64>,
    hashes: Vec<u64>,
}

/// Asks the CPU to start loading `group`'s cache line (a hint: no effect on what runs).
#[inline]
fn prefetch(group: &Group) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: a prefetch never faults and reads nothing the program sees; the pointer
        // comes from a reference.
        unsafe { _mm_prefetch((group as *const Group).cast::<i8>(), _MM_HINT_T0) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = group;
}

impl StateStore {
    pub fn new(codec: Arc<Codec>) -> Self {
        let words = codec.packed_words;
        let state_bytes = codec.packed_bytes();
        // state_bytes > 8 (words - 1): the last word keeps what is left of the bytes.
        let last_bits = (state_bytes * 8).saturating_sub(64 * words.saturating_sub(1));
        let last_mask = if last_bits >= 64 {
            u64::MAX
        } else {
            (1u64 << last_bits) - 1
        };
        StateStore {
            codec,
            words,
            state_bytes,
            last_mask,
            chunks: Vec::new(),
            len: 0,
            table: Vec::new(),
            slots: 0,
            bits: SlotBits::for_slots(0),
            scratch: vec![0; words],
            hashes: Vec::new(),
        }
    }

    pub fn codec(&self) -> &Codec {
        &self.codec
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `(chunk, first state id in it, its capacity in states)` for chunk `c`: chunks double
    /// from 64 states up to 16,384, then stay at that size.
    fn chunk_span(c: usize) -> (usize, usize) {
        let doubling = (CHUNK_STATES_LOG - FIRST_CHUNK_LOG + 1) as usize;
        if c < doubling {
            let start = ((1usize << c) - 1) << FIRST_CHUNK_LOG;
            (start, 1 << (FIRST_CHUNK_LOG as usize + c))
        } else {
            let first_fixed = ((1usize << doubling) - 1) << FIRST_CHUNK_LOG;
            (
                first_fixed + ((c - doubling) << CHUNK_STATES_LOG),
                1 << CHUNK_STATES_LOG,
            )
        }
    }

    /// The chunk holding state `id`, and the state's index in it.
    #[inline]
    fn locate(id: usize) -> (usize, usize) {
        let doubling = (CHUNK_STATES_LOG - FIRST_CHUNK_LOG + 1) as usize;
        let first_fixed = ((1usize << doubling) - 1) << FIRST_CHUNK_LOG;
        if id < first_fixed {
            let c = ((id >> FIRST_CHUNK_LOG) + 1).ilog2() as usize;
            (c, id - Self::chunk_span(c).0)
        } else {
            let rest = id - first_fixed;
            (
                doubling + (rest >> CHUNK_STATES_LOG),
                rest & ((1 << CHUNK_STATES_LOG) - 1),
            )
        }
    }

    /// State `id`'s bytes in the arena, and the spare bytes after them.
    #[inline]
    fn stored(&self, id: u32) -> &[u8] {
        let (c, i) = Self::locate(id as usize);
        &self.chunks[c][i * self.state_bytes..]
    }

    /// Packed word `j` of the state whose bytes start `bytes` ([`StateStore::stored`]): an
    /// unaligned load, with the bytes past the state masked off in the last word.
    #[inline]
    fn word(&self, bytes: &[u8], j: usize) -> u64 {
        let mut b = [0u8; 8];
        b.copy_from_slice(&bytes[8 * j..8 * j + 8]);
        let w = u64::from_le_bytes(b);
        if j + 1 == self.words {
            w & self.last_mask
        } else {
            w
        }
    }

    /// The packed words of state `id`, written to `out` (`codec().packed_words` long).
    #[inline]
    pub fn packed_into(&self, id: u32, out: &mut [u64]) {
        let bytes = self.stored(id);
        for (j, w) in out.iter_mut().enumerate() {
            *w = self.word(bytes, j);
        }
    }

    /// State `id`, unpacked into `out` (one bit per variable).
    #[inline]
    pub fn get_into(&self, id: u32, out: &mut [u64]) {
        self.with_packed(id, |p| self.codec.unpack(p, out));
    }

    /// Calls `f` with state `id`'s packed words, from a stack buffer for states of up to four
    /// words.
    #[inline]
    fn with_packed<R>(&self, id: u32, f: impl FnOnce(&[u64]) -> R) -> R {
        if self.words <= 4 {
            let mut buf = [0u64; 4];
            self.packed_into(id, &mut buf[..self.words]);
            f(&buf[..self.words])
        } else {
            let mut buf = vec![0u64; self.words];
            self.packed_into(id, &mut buf);
            f(&buf)
        }
    }

    /// State `id`, unpacked.
    pub fn get(&self, id: u32) -> Vec<u64> {
        let mut out = vec![0; self.codec.words];
        self.get_into(id, &mut out);
        out
    }

    #[inline]
    /// The hash the store files a packed state under: computed apart from the store, it lets
    /// another thread do that work ([`StateStore::insert_packed_hashed_batch`]).
    pub fn hash(words: &[u64]) -> u64 {
        let mut h = 0x243f_6a88_85a3_08d3u64;
        for &w in words {
            h = (h ^ w).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            h ^= h >> 29;
        }
        h ^= h >> 32;
        h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^ (h >> 31)
    }

    /// The slot where a probe for hash `h` starts, in a table of `slots` slots.
    #[inline]
    fn home(h: u64, slots: usize) -> usize {
        ((h as u128 * slots as u128) >> 64) as usize
    }

    /// Whether state `id` is `packed`. States are a word or two: an inline loop of word loads
    /// beats a call to `memcmp`.
    #[inline]
    fn is(&self, id: u32, packed: &[u64]) -> bool {
        let bytes = self.stored(id);
        (0..self.words).all(|j| self.word(bytes, j) == packed[j])
    }

    /// The slot holding `packed`, or the empty slot where it would go.
    #[inline]
    fn probe(&self, packed: &[u64], h: u64) -> (usize, bool) {
        let bits = self.bits;
        let tag = bits.tag(h);
        let start = Self::home(h, self.slots);
        let (mut g, mut lane) = (start / LANES, start % LANES);
        loop {
            let group = &self.table[g];
            while lane < LANES {
                let slot = group.slots[lane];
                if slot == 0 {
                    return (g * LANES + lane, false);
                }
                if slot & !bits.id_mask == tag && self.is(bits.id(slot), packed) {
                    return (g * LANES + lane, true);
                }
                lane += 1;
            }
            lane = 0;
            g += 1;
            if g == self.table.len() {
                g = 0;
            }
        }
    }

    /// The id stored in table slot `slot` (which holds a state).
    #[inline]
    fn id_at(&self, slot: usize) -> u32 {
        self.bits.id(self.table[slot / LANES].slots[slot % LANES])
    }

    fn table_full(&self) -> bool {
        (self.len + 1) * MAX_LOAD.1 > self.slots * MAX_LOAD.0
    }

    /// Groups of the table after one of `groups` groups: one to start (16 slots), then half
    /// as many again each time.
    fn grown(groups: usize) -> usize {
        (groups + groups / 2).max(groups + 1)
    }

    fn next_groups(&self) -> usize {
        Self::grown(self.table.len())
    }

    /// A table half as large again, filled from the arena. The old table is freed first (the
    /// states' hashes come from the arena, not from it), so a growth never holds both: the
    /// peak is the new table, not the two together (2.5 times the old one).
    fn grow_table(&mut self) {
        let groups = self.next_groups();
        let slots = groups * LANES;
        let bits = SlotBits::for_slots(slots);
        self.table = Vec::new();
        let mut table = vec![EMPTY_GROUP; groups];
        for id in 0..self.len {
            let h = self.with_packed(id as u32, Self::hash);
            let mut i = Self::home(h, slots);
            while table[i / LANES].slots[i % LANES] != 0 {
                i = if i + 1 == slots { 0 } else { i + 1 };
            }
            table[i / LANES].slots[i % LANES] = bits.slot(h, id);
        }
        self.table = table;
        self.slots = slots;
        self.bits = bits;
    }

    /// The id of `state` (unpacked), and whether it is new.
    pub fn insert(&mut self, state: &[u64]) -> (u32, bool) {
        let mut scratch = std::mem::take(&mut self.scratch);
        self.codec.pack(state, &mut scratch);
        let out = self.insert_packed(&scratch);
        self.scratch = scratch;
        out
    }

    fn insert_packed(&mut self, packed: &[u64]) -> (u32, bool) {
        if self.table_full() {
            self.grow_table();
        }
        self.insert_hashed(packed, Self::hash(packed))
    }

    /// [`StateStore::insert_packed`] with the hash known and the table known to have room.
    fn insert_hashed(&mut self, packed: &[u64], h: u64) -> (u32, bool) {
        let (slot, found) = self.probe(packed, h);
        if found {
            return (self.id_at(slot), false);
        }
        let id = self.len;
        let (c, i) = Self::locate(id);
        if c == self.chunks.len() {
            let (_, cap) = Self::chunk_span(c);
            self.chunks.push(vec![0; cap * self.state_bytes + PAD]);
        }
        let at = i * self.state_bytes;
        let dst = &mut self.chunks[c][at..at + self.state_bytes];
        for (j, w) in packed.iter().enumerate() {
            let b = w.to_le_bytes();
            let n = (self.state_bytes - 8 * j).min(8);
            dst[8 * j..8 * j + n].copy_from_slice(&b[..n]);
        }
        debug_assert!(
            packed.last().is_none_or(|&w| w & !self.last_mask == 0),
            "a packed state has bits past its packed width"
        );
        self.table[slot / LANES].slots[slot % LANES] = self.bits.slot(h, id);
        self.len += 1;
        (id as u32, true)
    }

    /// Inserts the `n` packed states laid end to end in `packed`, in order, writing each
    /// one's id and whether it is new to `out`: the same as inserting them one by one, but
    /// every state is hashed first and its table slot prefetched, so that the cache misses of
    /// the probes overlap.
    pub fn insert_packed_batch(&mut self, packed: &[u64], out: &mut Vec<(u32, bool)>) {
        let n = packed.len() / self.words;
        out.clear();
        while (self.len + n + 1) * MAX_LOAD.1 > self.slots * MAX_LOAD.0 {
            self.grow_table();
        }
        let mut hashes = std::mem::take(&mut self.hashes);
        hashes.clear();
        for p in packed.chunks_exact(self.words) {
            let h = Self::hash(p);
            hashes.push(h);
            prefetch(&self.table[Self::home(h, self.slots) / LANES]);
        }
        for (p, &h) in packed.chunks_exact(self.words).zip(&hashes) {
            out.push(self.insert_hashed(p, h));
        }
        self.hashes = hashes;
    }

    /// [`StateStore::insert_packed_batch`] with each state's [`StateStore::hash`] given.
    pub fn insert_packed_hashed_batch(
        &mut self,
        packed: &[u64],
        hashes: &[u64],
        out: &mut Vec<(u32, bool)>,
    ) {
        let n = hashes.len();
        debug_assert_eq!(packed.len(), n * self.words);
        out.clear();
        while (self.len + n + 1) * MAX_LOAD.1 > self.slots * MAX_LOAD.0 {
            self.grow_table();
        }
        for &h in hashes {
            prefetch(&self.table[Self::home(h, self.slots) / LANES]);
        }
        for (p, &h) in packed.chunks_exact(self.words).zip(hashes) {
            debug_assert_eq!(h, Self::hash(p));
            out.push(self.insert_hashed(p, h));
        }
    }

    /// The id of `state` (unpacked), if stored.
    pub fn find(&self, state: &[u64]) -> Option<u32> {
        if self.table.is_empty() {
            return None;
        }
        let mut packed = vec![0; self.words];
        self.codec.pack(state, &mut packed);
        let (slot, found) = self.probe(&packed, Self::hash(&packed));
        found.then(|| self.id_at(slot))
    }

    /// The bytes the next insert of a new state adds to what is live (0 when chunk and table
    /// have room). A growing table frees the old one before it allocates the new one.
    pub fn growth_bytes(&self) -> usize {
        let (c, _) = Self::locate(self.len);
        let chunk = if c == self.chunks.len() {
            Self::chunk_span(c).1 * self.state_bytes + PAD
        } else {
            0
        };
        let table = if self.table_full() {
            (self.next_groups() - self.table.len()) * std::mem::size_of::<Group>()
        } else {
            0
        };
        chunk + table
    }

    /// The bytes inserting `n` new states adds to what is live at most: the arena's next
    /// chunks and the table's growth (the largest table's size over the present one's).
    pub fn growth_bytes_for(&self, n: usize) -> usize {
        let (last, _) = Self::locate(self.len + n);
        let chunks: usize = (self.chunks.len()..=last)
            .map(|c| Self::chunk_span(c).1 * self.state_bytes + PAD)
            .sum();
        let mut groups = self.table.len();
        while (self.len + n + 1) * MAX_LOAD.1 > groups * LANES * MAX_LOAD.0 {
            groups = Self::grown(groups);
        }
        chunks + (groups - self.table.len()) * std::mem::size_of::<Group>()
    }

    /// The bytes the store holds: the arena's chunks and the table's slots.
    pub fn bytes(&self) -> usize {
        let arena: usize = self.chunks.iter().map(|c| c.capacity()).sum();
        arena + self.table.capacity() * std::mem::size_of::<Group>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Chunks tile the ids without gaps or overlaps, through the doubling ones and past them.
    #[test]
    fn chunks_tile_the_ids() {
        let mut expect = (0usize, 0usize);
        for id in 0..600_000usize {
            let (c, i) = StateStore::locate(id);
            let (start, cap) = StateStore::chunk_span(c);
            assert_eq!(start + i, id);
            assert!(i < cap);
            if i == 0 && id > 0 {
                assert_eq!(c, expect.0 + 1, "id {id}");
            }
            expect = (c, i);
        }
    }

    /// Inserting random states in two encodings: ids are handed out in first-insertion order,
    /// duplicates are found, and `find` and `get` agree with a plain map.
    #[test]
    fn insert_and_find_match_a_map() {
        let mut next = crate::engine::bits::xorshift(0x1234_5678_9abc_def1u64);
        let groups = vec![vec![0u32, 1, 2, 3, 4], vec![70, 71, 72]];
        for codec in [Codec::identity(100), Codec::new(100, &groups)] {
            let codec = Arc::new(codec);
            let mut store = StateStore::new(codec.clone());
            let mut seen: std::collections::HashMap<Vec<u64>, u32> = Default::default();
            for _ in 0..20_000 {
                let mut s = vec![0u64; 2];
                for g in &groups {
                    let k = next() as usize % (g.len() + 1);
                    if k < g.len() {
                        crate::engine::bits::set(&mut s, g[k] as usize);
                    }
                }
                // A few free bits, so that states repeat.
                for v in [10usize, 20, 64, 90] {
                    if next().is_multiple_of(2) {
                        crate::engine::bits::set(&mut s, v);
                    }
                }
                let fresh = seen.len() as u32;
                let want = *seen.entry(s.clone()).or_insert(fresh);
                let (id, new) = store.insert(&s);
                assert_eq!((id, new), (want, want == fresh));
                assert_eq!(store.find(&s), Some(id));
                assert_eq!(store.get(id), s);
            }
            assert_eq!(store.len(), seen.len());
            assert_eq!(store.find(&[1 << 50, 0]), None);
        }
    }

    /// A slot gives back its id at every table size, including the largest ones, where the
    /// id takes all 32 bits and no tag is left; the tag never reaches the id's bits.
    #[test]
    fn slots_keep_their_ids_at_every_size() {
        for slots in [128usize, 1 << 20, (1 << 31) - 16, 1 << 31, (1 << 32) - 16] {
            let bits = SlotBits::for_slots(slots);
            for id in [0usize, 1, slots / 2, slots * 4 / 5] {
                for h in [0u64, u64::MAX, 0x9e37_79b9_7f4a_7c15] {
                    let slot = bits.slot(h, id);
                    assert_ne!(slot, 0, "slots {slots} id {id}");
                    assert_eq!(bits.id(slot) as usize, id, "slots {slots} id {id}");
                    assert_eq!(slot & !bits.id_mask, bits.tag(h));
                }
            }
        }
    }

    /// States of 3, 8 and 9 bytes (24, 64 and 65 bits) come back as inserted, neighbours in
    /// the arena do not leak into each other's words, and duplicates are found.
    #[test]
    fn states_of_any_byte_width_round_trip() {
        let mut next = crate::engine::bits::xorshift(0x0ddb_a11c_afe5_eed5);
        for bits in [24usize, 64, 65] {
            let codec = Arc::new(Codec::identity(bits));
            let mut store = StateStore::new(codec.clone());
            let mut seen: std::collections::HashMap<Vec<u64>, u32> = Default::default();
            for _ in 0..5_000 {
                let mut s = vec![0u64; codec.words];
                for v in 0..bits {
                    // Few bits set, so that states repeat.
                    if next().is_multiple_of(8) {
                        crate::engine::bits::set(&mut s, v);
                    }
                }
                let fresh = seen.len() as u32;
                let want = *seen.entry(s.clone()).or_insert(fresh);
                assert_eq!(store.insert(&s), (want, want == fresh), "{bits} bits");
            }
            for (s, &id) in &seen {
                assert_eq!(&store.get(id), s, "{bits} bits");
                assert_eq!(store.find(s), Some(id));
            }
        }
    }

    /// What the memory limit is checked against: `growth_bytes` is exactly what the next
    /// insert adds to the store's bytes (the old table freed before the new one is made), and
    /// `growth_bytes_for(n)` at least what the next `n` inserts add, through many growths.
    #[test]
    fn growth_bytes_are_what_inserts_add() {
        let codec = Arc::new(Codec::identity(40));
        let mut store = StateStore::new(codec.clone());
        let state = |i: u64| vec![(i * 0x9e37_79b9) & ((1 << 40) - 1)];
        let mut ahead: Vec<(usize, usize, usize)> = Vec::new();
        for i in 0..200_000u64 {
            if i % 9_973 == 0 {
                ahead.push((
                    store.len() + 30_000,
                    store.bytes(),
                    store.growth_bytes_for(30_000),
                ));
            }
            let (before, growth) = (store.bytes(), store.growth_bytes());
            assert!(store.insert(&state(i)).1);
            assert_eq!(store.bytes() - before, growth, "insert {i}");
            for &(at, bytes, predicted) in &ahead {
                if store.len() == at {
                    assert!(
                        store.bytes() - bytes <= predicted,
                        "30,000 inserts before {at}"
                    );
                }
            }
        }
        assert!(store.table.len() > 100, "the table grew many times");
    }
}
