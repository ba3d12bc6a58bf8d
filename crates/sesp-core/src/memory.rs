//! What a request may allocate: its size is estimated before anything large is
//! allocated and checked against what the process has left, so an absurd request is
//! an error naming the parameter, not an aborted interpreter (a failed allocation in
//! Rust aborts the process; in Jupyter that kills the kernel).
//!
//! "Left" is the smallest of what the system reports (Linux): the memory available to
//! new allocations (`MemAvailable` in `/proc/meminfo`), the address space the process
//! may still map (`ulimit -v`: the limit in `/proc/self/limits` less `VmSize` in
//! `/proc/self/status`), and the cgroup's limit less its use (`memory.max` less
//! `memory.current`, cgroup v2). Where none is known (another OS) nothing is refused
//! here and allocations that can fail do so fallibly ([`reserve`]).

use crate::error::{Result, SespError};
use std::fs;

/// A request may take at most this share of what is left: the rest is for the caller's
/// copies, the interpreter and other threads.
pub const SHARE: f64 = 0.8;

fn field(text: &str, key: &str) -> Option<u64> {
    text.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l[key.len()..].split_whitespace().next()?.parse().ok())
}

fn mem_available() -> Option<u64> {
    let text = fs::read_to_string("/proc/meminfo").ok()?;
    field(&text, "MemAvailable:").map(|kb| kb * 1024)
}

fn address_space_left() -> Option<u64> {
    let limits = fs::read_to_string("/proc/self/limits").ok()?;
    let limit = field(&limits, "Max address space")?; // "unlimited" does not parse
    let status = fs::read_to_string("/proc/self/status").ok()?;
    let used = field(&status, "VmSize:")? * 1024;
    Some(limit.saturating_sub(used))
}

fn cgroup_left() -> Option<u64> {
    let cgroup = fs::read_to_string("/proc/self/cgroup").ok()?;
    // cgroup v2: a single line "0::/path"
    let path = cgroup.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = format!("/sys/fs/cgroup{}", path.trim_end());
    let max: u64 = fs::read_to_string(format!("{dir}/memory.max"))
        .ok()?
        .trim()
        .parse()
        .ok()?; // "max" (no limit) does not parse
    let current: u64 = fs::read_to_string(format!("{dir}/memory.current"))
        .ok()?
        .trim()
        .parse()
        .ok()?;
    Some(max.saturating_sub(current))
}

/// Bytes this process can still allocate, as far as the system says (None: unknown).
pub fn available() -> Option<u64> {
    [mem_available(), address_space_left(), cgroup_left()]
        .into_iter()
        .flatten()
        .min()
}

/// `bytes` as a short human number ("1.5 GB").
pub fn human(bytes: f64) -> String {
    const UNITS: [&str; 7] = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = bytes.max(0.0);
    let mut u = 0;
    while v >= 1000.0 && u + 1 < UNITS.len() {
        v /= 1000.0;
        u += 1;
    }
    if v >= 1e3 {
        format!("{bytes:.3e} B")
    } else if u == 0 || v >= 100.0 {
        format!("{v:.0} {}", UNITS[u])
    } else if v >= 10.0 {
        format!("{v:.1} {}", UNITS[u])
    } else {
        format!("{v:.2} {}", UNITS[u])
    }
}

/// Checks that `items` of `bytes_each` fit in [`SHARE`] of what is left; else an
/// [`SespError::InvalidParameter`] on `name` = `value` that says the estimate, what is
/// available and how many items would fit. `what` names the items ("kept samples").
pub fn check(
    name: &'static str,
    value: impl std::fmt::Display,
    items: f64,
    bytes_each: f64,
    what: &str,
) -> Result<()> {
    check_with(available(), name, value, items, bytes_each, what)
}

/// [`check`] against a given amount left (testable without the machine's state).
pub fn check_with(
    left: Option<u64>,
    name: &'static str,
    value: impl std::fmt::Display,
    items: f64,
    bytes_each: f64,
    what: &str,
) -> Result<()> {
    let need = items * bytes_each;
    let Some(left) = left else {
        return Ok(());
    };
    let allowed = SHARE * left as f64;
    if need.is_finite() && need <= allowed {
        return Ok(());
    }
    let fit = (allowed / bytes_each).floor();
    Err(SespError::invalid(
        name,
        value,
        format!(
            "{what}: {items:.4e} of them take about {} ({bytes_each:.0} B each), more \
             than {:.0} % of the {} this process has left; at most {fit:.4e} fit",
            human(need),
            100.0 * SHARE,
            human(left as f64),
        ),
    ))
}

/// Reserves room for `extra` more items in `v` fallibly: an allocator's refusal is an
/// error on `name` = `value`, not an abort.
pub fn reserve<T>(
    v: &mut Vec<T>,
    extra: usize,
    name: &'static str,
    value: impl std::fmt::Display,
    what: &str,
) -> Result<()> {
    v.try_reserve(extra).map_err(|_| {
        SespError::invalid(
            name,
            value,
            format!(
                "{what}: the allocator refused {} more; ask for fewer",
                human(extra as f64 * std::mem::size_of::<T>() as f64)
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_beyond_what_is_left_is_refused_with_the_estimate() {
        let gb = 1_000_000_000u64;
        assert!(check_with(Some(4 * gb), "samples", 1, 1e8, 25.0, "kept samples").is_ok());
        let err = check_with(Some(4 * gb), "samples", "4e9", 4e9, 25.0, "kept samples");
        let msg = err.unwrap_err().to_string();
        assert!(msg.starts_with("samples = 4e9 is out of range"), "{msg}");
        assert!(msg.contains("100 GB") && msg.contains("4.00 GB"), "{msg}");
        assert!(msg.contains("at most 1.2800e8 fit"), "{msg}");
        // unknown: nothing refused; an infinite estimate always is
        assert!(check_with(None, "samples", 1, 1e30, 25.0, "x").is_ok());
        assert!(check_with(Some(gb), "samples", 1, f64::INFINITY, 25.0, "x").is_err());
    }

    #[test]
    fn the_system_says_something_on_linux() {
        if cfg!(target_os = "linux") {
            let left = available().expect("/proc/meminfo");
            assert!(left > 1 << 20, "{left}");
        }
        assert_eq!(human(1.5e9), "1.50 GB");
        assert_eq!(human(2.3e20), "230 EB");
        assert_eq!(human(512.0), "512 B");
    }

    #[test]
    fn a_refused_reservation_is_an_error() {
        let mut v: Vec<u64> = Vec::new();
        let err = reserve(&mut v, usize::MAX / 4, "samples", 1, "kept samples");
        assert!(err.is_err());
        assert!(reserve(&mut v, 10, "samples", 1, "kept samples").is_ok());
    }
}
