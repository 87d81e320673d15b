//! "Did you mean" help shared by the parser (keywords, built-in functions) and the TOML file
//! loaders (robot and cell files: unknown keys).

/// Edit distance between two words, ignoring ASCII case: Levenshtein with adjacent
/// transpositions counted as one edit (optimal string alignment), because swapped letters are
/// the commonest typo (`MVOE`).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<u8> = a.bytes().map(|byte| byte.to_ascii_uppercase()).collect();
    let b: Vec<u8> = b.bytes().map(|byte| byte.to_ascii_uppercase()).collect();
    let width = b.len() + 1;
    // distances[i * width + j] = distance between a[..i] and b[..j].
    let mut distances = vec![0usize; (a.len() + 1) * width];
    for i in 0..=a.len() {
        distances[i * width] = i;
    }
    for (j, slot) in distances.iter_mut().enumerate().take(width) {
        *slot = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (distances[(i - 1) * width + j] + 1)
                .min(distances[i * width + j - 1] + 1)
                .min(distances[(i - 1) * width + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(distances[(i - 2) * width + j - 2] + 1);
            }
            distances[i * width + j] = best;
        }
    }
    distances[a.len() * width + b.len()]
}

/// The key of `known` nearest to an unknown TOML `key`, if it is close enough to be a likely
/// typo: within two edits, or a third of the key's length for long keys.
pub fn nearest_key<'k>(key: &str, known: &[&'k str]) -> Option<&'k str> {
    known
        .iter()
        .map(|k| (edit_distance(key, k), *k))
        .filter(|(distance, k)| *distance <= 2.max(k.len() / 3))
        .min_by_key(|(distance, _)| *distance)
        .map(|(_, k)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_matches_hand_counts() {
        // MOVE -> MOVES: one insertion; DELAY -> DEPART: L/P, A/A, Y/RT: three edits.
        assert_eq!(edit_distance("MOVE", "MOVES"), 1);
        assert_eq!(edit_distance("DELAY", "DEPART"), 3);
        assert_eq!(edit_distance("", "ABC"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("limit", "limits"), 1);
        // A swap of adjacent letters is one edit, and case does not count.
        assert_eq!(edit_distance("MVOE", "move"), 1);
        assert_eq!(edit_distance("alpah", "alpha"), 1);
    }

    #[test]
    fn nearest_key_suggests_likely_typos_only() {
        let keys = ["alpha", "limits", "colour", "mass"];
        assert_eq!(nearest_key("alfa", &keys), Some("alpha"));
        assert_eq!(nearest_key("Limits", &keys), Some("limits"));
        assert_eq!(nearest_key("color", &keys), Some("colour"));
        assert_eq!(nearest_key("max_speed", &keys), None);
        assert_eq!(nearest_key("weight", &keys), None);
    }
}
