//! Where a key is written in a scenario file, from the TOML reader's own spans
//! (`toml::de::DeTable`), so that an error points at the line of the key it names, including
//! the right element of an array of tables (`events[1].sigma`).

use std::ops::Range;
use toml::de::{DeTable, DeValue};

/// Line and column (1-based) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, col)
}

/// One step of a dotted key: a table key, or an index into an array.
#[derive(Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `cameras.cameras[1].focal_px` -> Key(cameras), Key(cameras), Index(1), Key(focal_px).
fn steps(dotted: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in dotted.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            out.push(Step::Key(name));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let end = stripped.find(']')?;
            out.push(Step::Index(stripped[..end].parse().ok()?));
            rest = &stripped[end + 1..];
        }
    }
    Some(out)
}

/// Where `dotted` (`learner.units`, `events[1].sigma`, `cameras.cameras[0].up`) is written in
/// `text`: the line and column of the key itself; for a key that is not written (a default), of
/// the deepest enclosing key or array element that is. `None` if the text is not TOML or
/// nothing of the path is written.
pub fn key_location(text: &str, dotted: &str) -> Option<(usize, usize)> {
    let doc = DeTable::parse(text).ok()?;
    let steps = steps(dotted)?;
    let mut found: Option<Range<usize>> = None;
    let mut here: Option<&DeValue> = None;
    let mut table: Option<&DeTable> = Some(doc.get_ref());
    for step in &steps {
        let next = match (step, table, here) {
            (Step::Key(k), Some(t), _) => t
                .iter()
                .find(|(key, _)| key.get_ref().as_ref() == *k)
                .map(|(key, v)| (key.span(), v)),
            (Step::Index(i), _, Some(DeValue::Array(items))) => {
                items.get(*i).map(|v| (v.span(), v))
            }
            _ => None,
        };
        let Some((span, value)) = next else { break };
        found = Some(span);
        here = Some(value.get_ref());
        table = match value.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => None,
        };
    }
    found.map(|s| line_col(text, s.start))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "trials = 10\n\n[learner]\nunits = 0\neps = { initial = nan, final = 0.05 }\n\n\
        [[events]]\nkind = \"noise\"\nfrom_trial = 1\nsigma = 1.0\n\n\
        [[events]]\nkind = \"noise\"\nfrom_trial = 5\nsigma = nan\n";

    #[test]
    fn keys_are_found_where_they_are_written() {
        assert_eq!(key_location(TEXT, "trials"), Some((1, 1)));
        assert_eq!(key_location(TEXT, "learner.units"), Some((4, 1)));
        // Inside an inline table: the key itself.
        assert_eq!(key_location(TEXT, "learner.eps.initial"), Some((5, 9)));
        // A key that is not written: its table.
        assert_eq!(key_location(TEXT, "learner.lambda.initial"), Some((3, 2)));
    }

    #[test]
    fn array_elements_are_told_apart() {
        assert_eq!(key_location(TEXT, "events[0].sigma"), Some((10, 1)));
        assert_eq!(key_location(TEXT, "events[1].sigma"), Some((15, 1)));
        assert_eq!(key_location(TEXT, "events[1].from_trial"), Some((14, 1)));
    }

    #[test]
    fn dotted_steps() {
        assert_eq!(
            steps("cameras.cameras[1].focal_px").unwrap(),
            vec![
                Step::Key("cameras"),
                Step::Key("cameras"),
                Step::Index(1),
                Step::Key("focal_px")
            ]
        );
        assert!(steps("a[x]").is_none());
        assert_eq!(key_location("not = [toml", "not"), None);
    }
}
