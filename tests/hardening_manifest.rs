//! Issue 8, the manifest and the pair: costs that would wrap around, limits out of range,
//! large manifests loading in linear time, and `w` editing a `pair.toml` instead of
//! regenerating it.

mod common;

use assert_cmd::Command;
use gsd::pair::{self, Disk, Limit};
use std::time::{Duration, Instant};

/// 2^63: two of these add up to 2^64, one more than a u64 holds.
const HALF_OF_2_64: &str = "9223372036854775808";

/// The greenhouse sample with two costs of 2^63 (on its first two modifications).
fn greenhouse_with_costs(first: &str, second: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let text = std::fs::read_to_string(&manifest).expect("read");
    let mut costs = text.match_indices("cost = 1").map(|(i, _)| i);
    let (a, b) = (costs.next().expect("cost 1"), costs.next().expect("cost 2"));
    let edited = format!(
        "{}cost = {first}{}cost = {second}{}",
        &text[..a],
        &text[a + 8..b],
        &text[b + 8..]
    );
    std::fs::write(&manifest, edited).expect("write");
    (dir, manifest)
}

/// The 1-based line of the `n`-th (0-based) `cost =` line of a manifest.
fn line_of_cost(manifest: &std::path::Path, n: usize) -> usize {
    let text = std::fs::read_to_string(manifest).expect("read");
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("cost ="))
        .nth(n)
        .map(|(i, _)| i + 1)
        .expect("cost line")
}

#[test]
fn two_costs_of_2_pow_63_are_an_error_at_the_second_cost() {
    let (_dir, manifest) = greenhouse_with_costs(HALF_OF_2_64, HALF_OF_2_64);
    let line = line_of_cost(&manifest, 1);
    for cmd in ["check", "design"] {
        let out = Command::cargo_bin("gsd")
            .expect("binary")
            .arg(cmd)
            .arg(&manifest)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.contains("costs add up past"), "{cmd}: {err}");
        assert!(err.contains(&format!("pair.toml:{line}:8")), "{cmd}: {err}");
        assert!(!String::from_utf8_lossy(&out.stdout).contains("cheapest"));
    }
}

#[test]
fn costs_that_add_up_to_exactly_u64_max_load_and_cost_what_they_add_up_to() {
    // 2^63 + (2^63 - 1) = 2^64 - 1 fits; the third candidate's cost 1 does not.
    let (_dir, manifest) = greenhouse_with_costs(HALF_OF_2_64, "9223372036854775807");
    let err = pair::load_manifest(&manifest, &Disk).expect_err("the third cost overflows");
    let text = err.to_string();
    assert!(text.contains("costs add up past"), "{text}");
    assert!(
        text.contains(&format!("pair.toml:{}:", line_of_cost(&manifest, 2))),
        "{text}"
    );

    // With the third cost 0 everything fits, and the dearest design costs exactly 2^64 - 1.
    let text = std::fs::read_to_string(&manifest).expect("read");
    let last = text.rfind("cost = 1").expect("third cost");
    let edited = format!("{}cost = 0{}", &text[..last], &text[last + 8..]);
    std::fs::write(&manifest, edited).expect("write");
    let p = pair::load_manifest(&manifest, &Disk).expect("fits in a u64");
    let all = p
        .design_from_names(&["remove-hose", "cover-lamps", "move-pail"])
        .expect("names");
    assert_eq!(p.design_cost(&all), u64::MAX);
}

#[test]
fn design_cost_saturates_instead_of_wrapping_for_candidates_added_after_loading() {
    let mut p =
        pair::load_manifest(&common::sample_copy("greenhouse", "").1, &Disk).expect("loads");
    let mut mods = p.modifications.clone();
    mods[0].cost = u64::MAX;
    mods[1].cost = 2;
    p.set_modifications(mods);
    let d = p
        .design_from_names(&["remove-hose", "cover-lamps"])
        .expect("names");
    assert_eq!(p.design_cost(&d), u64::MAX);
}

#[test]
fn a_huge_or_negative_search_limit_says_what_is_accepted_at_its_line() {
    for (value, found) in [
        ("99999999999999999999", "found 99999999999999999999"),
        ("-1", "found -1"),
        ("\"all\"", "found \"all\""),
        ("1.5", "found 1.5"),
    ] {
        let (_dir, manifest) = common::sample_copy("greenhouse", "");
        let text = std::fs::read_to_string(&manifest).expect("read");
        std::fs::write(
            &manifest,
            text.replace("max_upper = 0", &format!("max_upper = {value}")),
        )
        .expect("write");
        let line = std::fs::read_to_string(&manifest)
            .expect("read")
            .lines()
            .position(|l| l.starts_with("max_upper"))
            .expect("line")
            + 1;
        let out = Command::cargo_bin("gsd")
            .expect("binary")
            .arg("design")
            .arg(&manifest)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{value}: {err}");
        assert!(
            err.contains(&format!(
                "max_upper must be a whole number from 0 to {}, or \"any\", {found}",
                usize::MAX
            )),
            "{value}: {err}"
        );
        assert!(
            err.contains(&format!("pair.toml:{line}:13")),
            "{value}: {err}"
        );
    }
}

#[test]
fn limit_from_str_accepts_numbers_and_any_and_says_what_it_accepts() {
    assert_eq!("7".parse::<Limit>(), Ok(Limit::AtMost(7)));
    assert_eq!("any".parse::<Limit>(), Ok(Limit::Any));
    let err = "-1".parse::<Limit>().expect_err("negative");
    assert_eq!(
        err,
        format!(
            "expected a whole number from 0 to {}, or \"any\", found `-1`",
            usize::MAX
        )
    );
}

/// `n` candidates over the greenhouse atoms, the last of which names an unknown object.
fn many_candidates(n: usize, bad_last: bool) -> (tempfile::TempDir, std::path::PathBuf) {
    let mut extra = String::new();
    for i in 0..n {
        let obj = if bad_last && i + 1 == n {
            "no-such-lamp"
        } else if i % 2 == 0 {
            "lamp-1"
        } else {
            "lamp-2"
        };
        extra.push_str(&format!(
            "\n[[modification]]\nname = \"m{i}\"\nadd = [\"(covered {obj})\"]\n"
        ));
    }
    common::sample_copy("greenhouse", &extra)
}

#[test]
fn ten_thousand_candidates_load_in_linear_time() {
    let (_dir, manifest) = many_candidates(10_000, false);
    let t = Instant::now();
    let p = pair::load_manifest(&manifest, &Disk).expect("loads");
    let took = t.elapsed();
    assert_eq!(p.modifications.len(), 10_003);
    // Before the fix this took over 20 s of CPU in a release build (each atom was read from a
    // copy of the manifest padded to its offset); it now takes well under a second.
    assert!(took < Duration::from_secs(10), "took {took:?}");
}

#[test]
fn an_error_in_the_last_of_many_candidates_is_at_its_line_and_column() {
    let (_dir, manifest) = many_candidates(500, true);
    let text = std::fs::read_to_string(&manifest).expect("read");
    let line = text
        .lines()
        .position(|l| l.contains("no-such-lamp"))
        .expect("line")
        + 1;
    // `add = ["(covered no-such-lamp)"]`: the object starts at column 18.
    let column = text
        .lines()
        .nth(line - 1)
        .and_then(|l| l.find("no-such-lamp"))
        .expect("column")
        + 1;
    assert_eq!(column, 18);
    let err = pair::load_manifest(&manifest, &Disk)
        .expect_err("unknown object")
        .to_string();
    assert!(err.contains(&format!("pair.toml:{line}:{column}")), "{err}");
}
