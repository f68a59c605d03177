//! The report's conclusions: what braking and acceleration do to this bridge, one computed
//! sentence per topic, each with its number, its interval and its figure or table.

use vbi_plot::Section;

/// The topics of the conclusions, in the order they are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Topic {
    /// How sharply the braking sets in (Fig. 12).
    RiseTime,
    /// Where the braking starts (Fig. 12).
    BrakingPosition,
    /// How hard the vehicle brakes.
    Deceleration,
    /// How hard it speeds up (Tables 2–4).
    Acceleration,
    /// How fast it enters, from each entry state (Tables 2–4).
    Speed,
    /// The road class (Tables 2–4).
    RoadClass,
    /// The vehicle's state at entry (its fragment joins the contact one in one sentence).
    EntryState,
    /// Linear against unilateral contact.
    Contact,
    /// The design codes' allowances against the computed p95.
    DesignCodes,
}

/// Most sentences the section holds.
pub const MOST_SENTENCES: usize = 8;

/// The section "What braking and acceleration do to this bridge" from the sentences the
/// studies recorded; the entry-state and contact fragments make one sentence.
pub(super) fn section(conclusions: &[(Topic, String)], samples: usize) -> Section {
    let mut sorted: Vec<&(Topic, String)> = conclusions.iter().collect();
    sorted.sort_by_key(|(t, _)| *t);
    let mut sentences: Vec<String> = Vec::new();
    let fragment =
        |topic: Topic| sorted.iter().find(|(t, _)| *t == topic).map(|(_, s)| s.trim_end_matches('.').to_string());
    for (topic, text) in &sorted {
        match topic {
            Topic::EntryState => {
                let contact = fragment(Topic::Contact);
                sentences.push(match contact {
                    Some(c) => format!("{}; {}.", text.trim_end_matches('.'), c),
                    None => text.clone(),
                });
            }
            Topic::Contact if fragment(Topic::EntryState).is_some() => {}
            _ => sentences.push(text.clone()),
        }
    }
    sentences.truncate(MOST_SENTENCES);
    let list = sentences.iter().map(|s| format!("<li>{s}</li>")).collect::<String>();
    Section {
        heading: "What braking and acceleration do to this bridge".into(),
        paragraphs: vec![format!(
            "Computed from this run ({samples} Monte Carlo samples per cell; intervals are 95 % intervals of the mean; unilateral tyres and the vehicle's steady-state entry unless said otherwise):<ul class=\"conclusions\">{list}</ul>"
        )],
        figures: Vec::new(),
        tables: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_and_contact_make_one_sentence_and_the_order_is_fixed() {
        let c = vec![
            (Topic::Contact, "unilateral tyres change I by −0.01 to +0.02".to_string()),
            (Topic::RiseTime, "Sharp braking adds 0.2.".to_string()),
            (Topic::EntryState, "A steady-state entry raises I 1.2×.".to_string()),
        ];
        let s = section(&c, 400);
        let text = &s.paragraphs[0];
        assert!(text.contains("<li>Sharp braking adds 0.2.</li><li>A steady-state entry raises I 1.2×; unilateral tyres change I by −0.01 to +0.02.</li>"), "{text}");
    }
}
