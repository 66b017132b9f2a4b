//! "Did you mean": the known name closest to a mistyped one, for error messages.

/// `" (did you mean `X`?)"` for the known name closest to `name` (at most a third of its
/// letters off, case aside), else nothing.
pub fn did_you_mean<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> String {
    let limit = (name.chars().count() / 3).max(1);
    let best = known
        .into_iter()
        .filter(|k| *k != name)
        .map(|k| (edit_distance(&name.to_lowercase(), &k.to_lowercase()), k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, k)| (*d, k.to_string()));
    match best {
        Some((_, k)) => format!(" (did you mean `{k}`?)"),
        None => String::new(),
    }
}

/// Edit distance over chars, a swap of two neighbours counting as one edit (optimal string
/// alignment).
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::did_you_mean;

    #[test]
    fn suggests_the_closest_name_only_when_close() {
        assert_eq!(did_you_mean("fig5", ["fig4", "fig6", "axle"]), " (did you mean `fig4`?)");
        assert_eq!(did_you_mean("holdng", ["holding", "on"]), " (did you mean `holding`?)");
        assert_eq!(did_you_mean("fgi4", ["fig4", "axle"]), " (did you mean `fig4`?)");
        assert_eq!(did_you_mean("zzzz", ["fig4", "axle"]), "");
        assert_eq!(did_you_mean("b", ["B", "C"]), " (did you mean `B`?)");
    }
}
