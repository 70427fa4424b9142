//! Property test of scene input: random byte strings and random mutations of every example
//! scene in `scenes/` (deleted lines, swapped values, numbers replaced by 0, −1, NaN, ±1e308,
//! ±inf, huge arrays, stray bytes) never make parsing, validation or building the particles
//! panic, and every refusal is one line that names a key. Bounded and seeded, so a failure
//! reproduces.

use galsph::scene::{Scene, SceneError};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Parses and validates `text` (and, with `build`, builds the particles of a valid scene);
/// panics (failing the test) on a panic inside, or on a refusal without a key.
fn check(text: &str, what: &str, build: bool) {
    let outcome = std::panic::catch_unwind(|| -> Result<(), SceneError> {
        let scene = Scene::from_toml(text)?;
        scene.validate()?;
        // (a wall with coordinates of 1e308 once made this loop for ever: the build now refuses
        // regions and walls of more than galsph::scene::MAX_SITES lattice sites)
        if build {
            scene.build()?;
        }
        Ok(())
    });
    match outcome {
        Err(_) => panic!("{what}: parsing or validation panicked on:\n{text}"),
        Ok(Err(e)) => {
            assert!(
                !e.key.trim().is_empty(),
                "{what}: refusal without a key: {e}"
            );
            assert!(
                !e.to_string().contains('\n'),
                "{what}: refusal over several lines: {e}"
            );
        }
        Ok(Ok(())) => {}
    }
}

fn scene_texts() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("scenes/")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    assert!(out.len() >= 4, "only {} scenes", out.len());
    out
}

/// Byte offsets of the numbers in `text` (maximal runs of digits, '.', 'e', '-', '+' that start
/// with a digit or sign).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'+') && i + 1 < b.len() && b[i + 1].is_ascii_digit())
        {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || matches!(b[i], b'.' | b'e' | b'E' | b'-' | b'+' | b'_'))
            {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn mutate(text: &str, rng: &mut Pcg64) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match rng.gen_range(0..6) {
        0 => {
            // delete a line
            let k = rng.gen_range(0..lines.len());
            lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        1 => {
            // swap the values of two assignments
            let assigns: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains('='))
                .collect();
            if assigns.len() < 2 {
                return text.to_string();
            }
            let (a, b) = (
                assigns[rng.gen_range(0..assigns.len())],
                assigns[rng.gen_range(0..assigns.len())],
            );
            let value = |l: &str| {
                l.split_once('=')
                    .map(|(_, v)| v.to_string())
                    .unwrap_or_default()
            };
            let key = |l: &str| {
                l.split_once('=')
                    .map(|(k, _)| k.to_string())
                    .unwrap_or_default()
            };
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            out[a] = format!("{}={}", key(lines[a]), value(lines[b]));
            out[b] = format!("{}={}", key(lines[b]), value(lines[a]));
            out.join("\n")
        }
        2 | 3 => {
            // replace a number by an extreme or invalid one
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_string();
            }
            let (s, e) = nums[rng.gen_range(0..nums.len())];
            let with = [
                "0", "-1", "nan", "1e308", "-1e308", "inf", "-inf", "0.0", "1e-308", "3",
            ][rng.gen_range(0..10)];
            format!("{}{}{}", &text[..s], with, &text[e..])
        }
        4 => {
            // a huge array in place of a number
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_string();
            }
            let (s, e) = nums[rng.gen_range(0..nums.len())];
            let n = rng.gen_range(3..20_000);
            let huge = format!("[{}]", vec!["1.0"; n].join(", "));
            format!("{}{}{}", &text[..s], huge, &text[e..])
        }
        _ => {
            // stray bytes at a random place
            let mut bytes = text.as_bytes().to_vec();
            let at = rng.gen_range(0..=bytes.len());
            let junk: Vec<u8> = (0..rng.gen_range(1..8)).map(|_| rng.gen()).collect();
            bytes.splice(at..at, junk);
            String::from_utf8_lossy(&bytes).into_owned()
        }
    }
}

#[test]
fn random_bytes_never_panic_and_refusals_name_a_key() {
    let mut rng = Pcg64::seed_from_u64(20);
    for k in 0..300 {
        let n = rng.gen_range(0..400);
        let bytes: Vec<u8> = (0..n).map(|_| rng.gen()).collect();
        check(
            &String::from_utf8_lossy(&bytes),
            &format!("random string {k}"),
            true,
        );
    }
}

#[test]
fn mutated_example_scenes_never_panic_and_refusals_name_a_key() {
    let mut rng = Pcg64::seed_from_u64(2004);
    for (name, text) in scene_texts() {
        check(&text, &name, true);
        for k in 0..120 {
            // one to three mutations on top of each other
            let mut t = text.clone();
            for _ in 0..rng.gen_range(1..4) {
                t = mutate(&t, &mut rng);
            }
            check(&t, &format!("{name}, mutation {k}"), true);
        }
    }
}
