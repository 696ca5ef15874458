//! Resource limits (SPEC §9): memory in bytes, counted by the allocator.
//!
//! Every search, grounding and design walk stops cleanly when the process's live heap would
//! pass [`MemoryLimit`]. The bytes are counted by [`CountingAlloc`], which the `gsd` binary
//! (and the integration tests) install as the global allocator; a program that uses the
//! library without installing it gets no memory limit (nothing is counted, nothing stops).
//!
//! A loop that grows a structure checks [`MemoryLimit::allows`] with the bytes its next growth
//! takes (a `Vec` doubles), so the limit is met before the allocation, not after it fails.

use std::alloc::{GlobalAlloc, Layout, System};
use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static INSTALLED: AtomicBool = AtomicBool::new(false);
/// The process's memory limit as set by the program (`--max-memory`); 0 while unset.
static PROCESS_LIMIT: AtomicU64 = AtomicU64::new(0);

/// The system allocator, counting live bytes.
pub struct CountingAlloc;

// SAFETY: every call forwards to `System` with the same layout; the counters are only
// arithmetic beside it.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                grew(new_size - layout.size());
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

fn grew(bytes: usize) {
    let now = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    if now > PEAK.load(Ordering::Relaxed) {
        PEAK.fetch_max(now, Ordering::Relaxed);
    }
    if !INSTALLED.load(Ordering::Relaxed) {
        INSTALLED.store(true, Ordering::Relaxed);
    }
}

/// Live heap bytes now (0 where [`CountingAlloc`] is not installed).
pub fn live_bytes() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// The most live heap bytes so far.
pub fn peak_bytes() -> usize {
    PEAK.load(Ordering::Relaxed)
}

/// Whether [`CountingAlloc`] is counting this process's allocations.
pub fn counting() -> bool {
    INSTALLED.load(Ordering::Relaxed)
}

/// A cap on the process's live heap, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    pub bytes: u64,
}

impl MemoryLimit {
    /// No cap.
    pub const UNLIMITED: MemoryLimit = MemoryLimit { bytes: u64::MAX };

    /// The default: three quarters of the machine's memory (so the machine stays usable), or
    /// 4 GiB where the total cannot be read.
    pub fn machine_default() -> MemoryLimit {
        let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|rest| {
                    rest.trim()
                        .trim_end_matches("kB")
                        .trim()
                        .parse::<u64>()
                        .ok()
                })
                .map(|kib| kib.saturating_mul(1024))
        });
        MemoryLimit {
            bytes: total.map_or(4 << 30, |t| t / 4 * 3),
        }
    }

    /// The limit every search, grounding and design walk uses unless told otherwise: the one
    /// set with [`MemoryLimit::set_process_default`] (the CLI's `--max-memory`), else
    /// [`MemoryLimit::machine_default`]. The heap it caps is the whole process's, so one
    /// setting for the process is what a user means by the flag.
    pub fn process_default() -> MemoryLimit {
        match PROCESS_LIMIT.load(Ordering::Relaxed) {
            0 => MemoryLimit::machine_default(),
            bytes => MemoryLimit { bytes },
        }
    }

    /// Make `self` the [`MemoryLimit::process_default`].
    pub fn set_process_default(self) {
        PROCESS_LIMIT.store(self.bytes.max(1), Ordering::Relaxed);
    }

    /// Whether `extra` more bytes on top of the live heap stay within the cap.
    pub fn allows(&self, extra: usize) -> bool {
        (live_bytes() as u64).saturating_add(extra as u64) <= self.bytes
    }
}

impl std::str::FromStr for MemoryLimit {
    type Err = String;

    /// `4G`, `512M`, `1.5G`, `300K`, `1T` or a plain byte count; `GB`, `GiB` and lower case
    /// are read the same (powers of 1024); `none` for no cap.
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        if t.eq_ignore_ascii_case("none") || t.eq_ignore_ascii_case("unlimited") {
            return Ok(MemoryLimit::UNLIMITED);
        }
        let split = t
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(t.len());
        let (num, unit) = t.split_at(split);
        let scale: u64 = match unit.trim().to_ascii_lowercase().as_str() {
            "" | "b" => 1,
            "k" | "kb" | "kib" => 1 << 10,
            "m" | "mb" | "mib" => 1 << 20,
            "g" | "gb" | "gib" => 1 << 30,
            "t" | "tb" | "tib" => 1 << 40,
            _ => {
                return Err(format!(
                    "`{s}` is not a size: expected a number and a unit such as 4G, 512M or 300K"
                ));
            }
        };
        let value: f64 = num
            .parse()
            .map_err(|_| format!("`{s}` is not a size: expected a number such as 4G or 512M"))?;
        let bytes = value * scale as f64;
        if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
            return Err(format!(
                "`{s}` is not a size this machine can hold (from 1 byte to 16 EiB)"
            ));
        }
        Ok(MemoryLimit {
            bytes: bytes as u64,
        })
    }
}

impl fmt::Display for MemoryLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if *self == MemoryLimit::UNLIMITED {
            f.write_str("none")
        } else {
            f.write_str(&human_bytes(self.bytes))
        }
    }
}

/// `1.5 GiB`, `12.0 MiB`, `300 B`.
pub fn human_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["KiB", "MiB", "GiB", "TiB", "PiB"];
    if bytes < 1024 {
        return format!("{bytes} B");
    }
    let mut v = bytes as f64 / 1024.0;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    format!("{v:.1} {}", UNITS[unit])
}

/// A resource limit reached (exit 3): which resource, the figure reached, the flag that raises
/// it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LimitHit {
    /// What ran out: `memory`, `designs`, `ground actions`, `states`.
    pub resource: &'static str,
    /// What was reached when it stopped, in words ("2.0 GiB with 1,234,567 states stored").
    pub reached: String,
    /// The flag that raises the limit, with its current value (`--max-memory 2.0 GiB`).
    pub flag: String,
}

impl fmt::Display for LimitHit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} limit reached: {} (raise it with {})",
            self.resource, self.reached, self.flag
        )
    }
}

impl std::error::Error for LimitHit {}

/// `1234567` as `1,234,567`.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::with_capacity(s.len() + s.len() / 3);
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_powers_of_1024() {
        let p = |s: &str| s.parse::<MemoryLimit>().map(|m| m.bytes);
        assert_eq!(p("4G"), Ok(4 << 30));
        assert_eq!(p("512m"), Ok(512 << 20));
        assert_eq!(p("1.5GiB"), Ok(3 << 29));
        assert_eq!(p("300 KB"), Ok(300 << 10));
        assert_eq!(p("1000"), Ok(1000));
        assert_eq!(p("none"), Ok(u64::MAX));
        assert!(p("-1G").is_err());
        assert!(p("4X").is_err());
        assert!(p("0").is_err());
        assert!(p("99999999999T").is_err());
    }

    #[test]
    fn figures_read_as_people_write_them() {
        assert_eq!(thousands(1_234_567), "1,234,567");
        assert_eq!(thousands(999), "999");
        assert_eq!(human_bytes(3 << 29), "1.5 GiB");
        assert_eq!(human_bytes(12), "12 B");
    }
}
