//! Packing states for storage: a finite-domain variable per mutex group.
//!
//! Searches work on states as bitsets over the task's variables (one bit per atom), which is
//! what successor generation and the goal test want. What they store is packed: the atoms of
//! a mutex group (at most one true) become one field of `⌈log₂(n + 1)⌉` bits holding 0 for
//! "none" or 1 + the index of the true atom; atoms in no group keep one bit each. A
//! Logistics package's 14 `at`/`in` atoms take 4 bits instead of 14.
//!
//! Packing is a bijection on the states that respect the groups, so states compare equal
//! packed exactly when they do unpacked, and the search visits the same states in the same
//! order whatever the encoding.

use super::bits;
use super::task::MaskAction;
use crate::ground::mutex::MutexGroups;
use crate::ground::{AtomId, FluentTable};

/// Binary variables copied as one shifted run: `len` bits from `src_word` at `src_shift`
/// to `dst_word` at `dst_shift`. Runs never cross a word on either side.
#[derive(Clone, Debug)]
struct Run {
    src_word: usize,
    src_shift: u32,
    dst_word: usize,
    dst_shift: u32,
    mask: u64,
}

/// One group's field.
#[derive(Clone, Debug)]
struct Field {
    /// The words of the unpacked state holding the group's atoms, with their masks.
    segments: Vec<(usize, u64)>,
    /// Bit position in the packed state, and width.
    pos: usize,
    width: u32,
    /// The group's variables, ascending: value `k` is `vars[k - 1]`.
    vars: Vec<u32>,
}

/// One word's share of a field, for packing: the group's bits in word `src_word` of the
/// unpacked state, and the value of its lowest bit (`base`; the others follow in order).
#[derive(Clone, Copy, Debug)]
struct Segment {
    src_word: u32,
    dst_word: u32,
    dst_shift: u32,
    base: u32,
    mask: u64,
}

/// How one task's states are packed.
#[derive(Clone, Debug)]
pub struct Codec {
    /// Words of an unpacked state (one bit per variable).
    pub words: usize,
    /// Words of a packed state.
    pub packed_words: usize,
    /// Bits of a packed state.
    pub packed_bits: usize,
    runs: Vec<Run>,
    fields: Vec<Field>,
    /// The fields' segments, flat: what `pack` walks.
    segments: Vec<Segment>,
    /// Where each variable lives in a packed state.
    place: Vec<Place>,
}

/// A variable's place in a packed state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    /// One bit, at this position.
    Bit(u32),
    /// This value of this field.
    Field(u32, u32),
}

/// Actions applied to packed states directly: `(s & !clear) | set` per packed word, for each
/// action whose effect on every field is known from its precondition (no conditional
/// effects; a deleted atom of a group is the group's value by the precondition, or the action
/// adds another). The other actions are applied unpacked and packed again.
#[derive(Clone, Debug, Default)]
pub struct PackedActions {
    words: usize,
    /// Per action, `clear` then `set`, `words` each; empty for an action not applied packed.
    masks: Vec<Vec<u64>>,
}

impl PackedActions {
    /// No action applied packed.
    pub fn none(actions: usize, words: usize) -> PackedActions {
        PackedActions {
            words,
            masks: vec![Vec::new(); actions],
        }
    }

    /// `clear` and `set` of action `i`, if it is applied packed.
    #[inline]
    pub fn get(&self, i: usize) -> Option<(&[u64], &[u64])> {
        let m = &self.masks[i];
        (!m.is_empty()).then(|| m.split_at(self.words))
    }
}

/// The widest group a field takes; larger groups are split (any subset of a mutex group is
/// one).
const MAX_GROUP: usize = 1 << 12;

impl Codec {
    /// One bit per variable: packing is a copy.
    pub fn identity(num_vars: usize) -> Codec {
        Codec::identity_of(num_vars)
    }

    fn identity_of(num_vars: usize) -> Codec {
        let words = bits::words_for(num_vars);
        Codec {
            words,
            packed_words: words,
            packed_bits: num_vars,
            runs: Vec::new(),
            fields: Vec::new(),
            segments: Vec::new(),
            place: (0..num_vars as u32).map(Place::Bit).collect(),
        }
    }

    /// `groups` are disjoint sets of variable indices, each of which no state reachable in
    /// the task has two of; groups of fewer than two variables are ignored.
    pub fn new(num_vars: usize, groups: &[Vec<u32>]) -> Codec {
        let words = bits::words_for(num_vars);
        let mut in_group = vec![false; num_vars];
        let mut chunks: Vec<Vec<u32>> = Vec::new();
        for g in groups.iter().filter(|g| g.len() >= 2) {
            // Values follow the variables' order, word by word: what `pack` counts.
            let mut g = g.clone();
            g.sort_unstable();
            for c in g.chunks(MAX_GROUP - 1) {
                if c.len() >= 2 {
                    chunks.push(c.to_vec());
                }
            }
        }
        for c in &chunks {
            for &v in c {
                in_group[v as usize] = true;
            }
        }
        // Binary variables first, in order, as runs.
        let mut runs: Vec<Run> = Vec::new();
        let mut place = vec![Place::Bit(0); num_vars];
        let mut dst = 0usize;
        for (v, _) in in_group.iter().enumerate().filter(|(_, g)| !**g) {
            place[v] = Place::Bit(dst as u32);
            let (sw, ss) = (v / 64, (v % 64) as u32);
            let (dw, ds) = (dst / 64, (dst % 64) as u32);
            match runs.last_mut() {
                Some(r)
                    if r.src_word == sw
                        && r.dst_word == dw
                        && r.src_shift + r.mask.count_ones() == ss
                        && r.dst_shift + r.mask.count_ones() == ds =>
                {
                    r.mask = (r.mask << 1) | 1;
                }
                _ => runs.push(Run {
                    src_word: sw,
                    src_shift: ss,
                    dst_word: dw,
                    dst_shift: ds,
                    mask: 1,
                }),
            }
            dst += 1;
        }
        let mut fields = Vec::new();
        let mut flat = Vec::new();
        for c in chunks {
            let width = usize::BITS - c.len().leading_zeros();
            // A field never crosses a word of the packed state: one shift writes it.
            if dst % 64 + width as usize > 64 {
                dst = dst.next_multiple_of(64);
            }
            let mut segments: Vec<(usize, u64)> = Vec::new();
            for &v in &c {
                let (w, b) = (v as usize / 64, v % 64);
                match segments.iter_mut().find(|s| s.0 == w) {
                    Some(s) => s.1 |= 1 << b,
                    None => segments.push((w, 1 << b)),
                }
            }
            let mut base = 1;
            for &(w, m) in &segments {
                flat.push(Segment {
                    src_word: w as u32,
                    dst_word: (dst / 64) as u32,
                    dst_shift: (dst % 64) as u32,
                    base,
                    mask: m,
                });
                base += m.count_ones();
            }
            for (k, &v) in c.iter().enumerate() {
                place[v as usize] = Place::Field(fields.len() as u32, k as u32 + 1);
            }
            fields.push(Field {
                segments,
                pos: dst,
                width,
                vars: c,
            });
            dst += width as usize;
        }
        Codec {
            words,
            packed_words: bits::words_for(dst),
            packed_bits: dst,
            runs,
            fields,
            segments: flat,
            place,
        }
    }

    /// The packed form of `actions` ([`PackedActions`]).
    pub fn packed_actions(&self, actions: &[MaskAction]) -> PackedActions {
        PackedActions {
            words: self.packed_words,
            masks: actions.iter().map(|a| self.packed_masks(a)).collect(),
        }
    }

    fn packed_masks(&self, a: &MaskAction) -> Vec<u64> {
        if !a.cond.is_empty() {
            return Vec::new();
        }
        let w = self.packed_words;
        let (mut clear, mut set) = (vec![0u64; w], vec![0u64; w]);
        let field_mask = |f: &Field| ((1u64 << f.width) - 1) << (f.pos % 64);
        // Per field: the value the precondition fixes, the value added, whether one deleted.
        let n = self.fields.len();
        let (mut known, mut added, mut deleted) = (vec![0u32; n], vec![0u32; n], vec![false; n]);
        for v in bits::ones(&a.pre_pos) {
            if let Place::Field(f, k) = self.place[v] {
                known[f as usize] = k;
            }
        }
        for v in bits::ones(&a.del) {
            match self.place[v] {
                Place::Bit(b) => bits::set(&mut clear, b as usize),
                Place::Field(f, k) => {
                    let f = f as usize;
                    if known[f] == 0 {
                        // Deleting what may or may not be the value: not a mask.
                        deleted[f] = true;
                    } else if known[f] == k {
                        deleted[f] = true;
                        known[f] = u32::MAX;
                    }
                }
            }
        }
        for v in bits::ones(&a.add) {
            match self.place[v] {
                Place::Bit(b) => {
                    bits::set(&mut clear, b as usize);
                    bits::set(&mut set, b as usize);
                }
                Place::Field(f, k) => added[f as usize] = k,
            }
        }
        for (i, f) in self.fields.iter().enumerate() {
            let word = f.pos / 64;
            if added[i] != 0 {
                clear[word] |= field_mask(f);
                set[word] |= (added[i] as u64) << (f.pos % 64);
            } else if deleted[i] {
                if known[i] != u32::MAX {
                    return Vec::new();
                }
                clear[word] |= field_mask(f);
            }
        }
        clear.extend_from_slice(&set);
        clear
    }

    /// The packing a search from `init` (sorted atom ids) uses: the groups of `groups` that
    /// hold there ([`MutexGroups::partition`]), over the table's variables; a plain copy when
    /// packing would not save a byte of the store's arena (a copy is faster).
    pub fn for_init(table: &FluentTable, groups: &MutexGroups, init: &[AtomId]) -> Codec {
        let c = Codec::finite_domain(table, groups, init);
        // A plain copy stores one bit per variable.
        if c.packed_bytes() >= table.num_vars().div_ceil(8) {
            Codec::identity(table.num_vars())
        } else {
            c
        }
    }

    /// The finite-domain packing from `init`, whether or not it saves anything.
    pub fn finite_domain(table: &FluentTable, groups: &MutexGroups, init: &[AtomId]) -> Codec {
        Codec::new(table.num_vars(), &groups.partition_vars(table, init))
    }

    /// Bytes of a packed state: what the state store keeps per state.
    pub fn packed_bytes(&self) -> usize {
        self.packed_bits.div_ceil(8)
    }

    /// Whether packing is a plain copy.
    pub fn is_identity(&self) -> bool {
        self.fields.is_empty()
    }

    /// Finite-domain variables (groups) in the packing.
    pub fn groups(&self) -> usize {
        self.fields.len()
    }

    pub fn pack(&self, state: &[u64], out: &mut [u64]) {
        if self.is_identity() {
            out.copy_from_slice(state);
            return;
        }
        out.fill(0);
        for r in &self.runs {
            out[r.dst_word] |= ((state[r.src_word] >> r.src_shift) & r.mask) << r.dst_shift;
        }
        // A group's value is 1 + the rank of its true atom among its bits; each segment
        // adds its share (at most one is not 0), without a branch.
        for g in &self.segments {
            let x = state[g.src_word as usize] & g.mask;
            let low = x & x.wrapping_neg();
            let rank = (g.mask & low.wrapping_sub(1)).count_ones() + g.base;
            let value = if x == 0 { 0 } else { rank as u64 };
            out[g.dst_word as usize] |= value << g.dst_shift;
        }
    }

    pub fn unpack(&self, packed: &[u64], out: &mut [u64]) {
        if self.is_identity() {
            out.copy_from_slice(packed);
            return;
        }
        out.fill(0);
        for r in &self.runs {
            out[r.src_word] |= ((packed[r.dst_word] >> r.dst_shift) & r.mask) << r.src_shift;
        }
        for f in &self.fields {
            let value = read_bits(packed, f.pos, f.width) as usize;
            if value > 0 {
                bits::set(out, f.vars[value - 1] as usize);
            }
        }
    }

    /// Whether `state` has at most one atom of each group: the states [`Codec::pack`]
    /// keeps intact.
    pub fn respects(&self, state: &[u64]) -> bool {
        self.fields.iter().all(|f| {
            f.segments
                .iter()
                .map(|&(w, m)| (state[w] & m).count_ones())
                .sum::<u32>()
                <= 1
        })
    }
}

/// The `width` bits at `pos` (never across a word: see [`Codec::new`]).
fn read_bits(packed: &[u64], pos: usize, width: u32) -> u64 {
    (packed[pos / 64] >> (pos % 64)) & ((1u64 << width) - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Packing then unpacking gives back every state that respects the groups, over layouts
    /// where groups and runs cross word boundaries on both sides; the packed width is what
    /// the groups need.
    #[test]
    fn unpack_inverts_pack() {
        let mut next = crate::engine::bits::xorshift(0x9e37_79b9_7f4a_7c15u64);
        for vars in [3usize, 64, 65, 130, 300] {
            // Random disjoint groups of 2..40 variables.
            let mut order: Vec<u32> = (0..vars as u32).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, (next() % (i as u64 + 1)) as usize);
            }
            let mut groups = Vec::new();
            let mut rest = &order[..];
            while rest.len() > 2 && !next().is_multiple_of(3) {
                let n = 2 + (next() % 39) as usize;
                let (g, r) = rest.split_at(n.min(rest.len()));
                groups.push(g.to_vec());
                rest = r;
            }
            let codec = Codec::new(vars, &groups);
            let binary = vars - groups.iter().map(Vec::len).sum::<usize>();
            let need: usize = groups
                .iter()
                .map(|g| (usize::BITS - g.len().leading_zeros()) as usize)
                .sum();
            // Fields do not cross words, which may leave a few bits of each word unused.
            assert!(codec.packed_bits >= binary + need);
            assert!(codec.packed_bits <= binary + need + 12 * codec.packed_words);
            let (mut packed, mut back) = (vec![0; codec.packed_words], vec![0; codec.words]);
            for _ in 0..500 {
                let mut s = vec![0u64; codec.words];
                for g in &groups {
                    let k = next() as usize % (g.len() + 1);
                    if k < g.len() {
                        bits::set(&mut s, g[k] as usize);
                    }
                }
                for &v in rest {
                    if next().is_multiple_of(2) {
                        bits::set(&mut s, v as usize);
                    }
                }
                assert!(codec.respects(&s));
                codec.pack(&s, &mut packed);
                codec.unpack(&packed, &mut back);
                assert_eq!(back, s, "{vars} variables, groups {groups:?}");
            }
        }
    }
}
