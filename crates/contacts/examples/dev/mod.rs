//! What the development examples share: a Voisard trial read plainly (no gap filling: the
//! development trials' walks lose few packets), and the label pairs.

/// `(acc, gyr, labels JSON text)` of Voisard trial `<s>-<t>` in `dir` (its `GaitData`).
pub fn voisard_trial(dir: &std::path::Path, s: &str, t: u32) -> (Vec<f32>, Vec<f32>, String) {
    let text = std::fs::read_to_string(dir.join(format!("{s}-{t}_lb.txt"))).unwrap();
    let (mut acc, mut gyr) = (Vec::new(), Vec::new());
    for line in text.lines().skip(2) {
        let v: Vec<f32> = line
            .split('\t')
            .map(|x| x.trim().parse().unwrap_or(0.0))
            .collect();
        if v.len() < 7 {
            continue;
        }
        acc.extend_from_slice(&v[1..4]);
        gyr.extend_from_slice(&v[4..7]);
    }
    let labels = std::fs::read_to_string(dir.join(format!("{s}-{t}.json"))).unwrap();
    (acc, gyr, labels)
}

/// The `[a, b]` pairs of the labels' list `key` (`TrialBoundaries`: one pair).
pub fn label_pairs(labels: &str, key: &str) -> Vec<(usize, usize)> {
    let a = labels.find(key).unwrap();
    let end = if key.ends_with("Events") { "]]" } else { "]" };
    let b = a + labels[a..].find(end).unwrap();
    let v: Vec<usize> = labels[a..b]
        .split(|c: char| !c.is_ascii_digit())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect();
    v.chunks(2).map(|c| (c[0], c[1])).collect()
}
