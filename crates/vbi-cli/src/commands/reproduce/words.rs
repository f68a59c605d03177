//! The report's cells in words with units, never as scenario keys.

/// The built-in example's name in the report's words: "example3" → "Example 3".
pub(super) fn example_name(example: &str) -> String {
    match example.strip_prefix("example") {
        Some(rest) if !rest.is_empty() && rest.chars().all(|c| c.is_ascii_digit()) => format!("Example {rest}"),
        _ => example.to_string(),
    }
}

/// A figure's id in the report's label style: "fig6a" → "Fig. 6(a)", "fig12" → "Fig. 12".
pub(super) fn figure_label(id: &str) -> String {
    let Some(rest) = id.strip_prefix("fig") else { return id.to_string() };
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    let letters = &rest[digits.len()..];
    if digits.is_empty() {
        id.to_string()
    } else if letters.is_empty() {
        format!("Fig. {digits}")
    } else {
        format!("Fig. {digits}({})", letters.chars().map(String::from).collect::<Vec<_>>().join(", "))
    }
}

/// A road class word of the scenario in the report's words: "very-poor" → "Very poor (ISO D)".
pub(super) fn road_class(class: &str) -> String {
    match class {
        "good" => "Good (ISO A)".into(),
        "average" => "Average (ISO B)".into(),
        "poor" => "Poor (ISO C)".into(),
        "very-poor" => "Very poor (ISO D)".into(),
        other => other.to_string(),
    }
}

/// A wheel-input model word in the report's words.
pub(super) fn input_model(input: &str) -> String {
    match input {
        "nonstationary" => "non-stationary inputs".into(),
        "stationary" => "stationary inputs".into(),
        "spatial" => "spatial (exact) inputs".into(),
        other => format!("{other} inputs"),
    }
}

fn number(value: &toml::Value) -> String {
    match value {
        toml::Value::Float(x) if x.abs() >= 1e5 => format!("{x:e}"),
        toml::Value::Float(x) => format!("{x}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => if *b { "on" } else { "off" }.to_string(),
        other => other.to_string(),
    }
}

/// One override in words with its unit: ("motion.initial_speed", 10.0) → "v0 = 10 m/s".
pub(super) fn setting(key: &str, value: &toml::Value) -> String {
    let text = number(value);
    match key {
        "road.class" => format!("{} road", road_class(&text)),
        "road.input" => input_model(&text),
        "road.convention" if text == "paper" => "the paper's roughness scaling".into(),
        "road.convention" => "ISO 8608 roughness scaling".into(),
        "road.trailing" => format!("{text} rear-wheel delay"),
        "motion.initial_speed" => format!("v0 = {text} m/s"),
        "motion.acceleration" => format!("a = {text} m/s²"),
        "motion.braking.position" => format!("braking from x = {text} m"),
        "motion.braking.rise_time" => format!("rise time {text} s"),
        "motion.braking.deceleration" => format!("deceleration {text} m/s²"),
        "bridge.bearing_stiffness" => format!("bearing stiffness {text} N/m"),
        "vehicle.load_transfer" => format!("load transfer {text}"),
        "vehicle.contact" => format!("{text} tyres"),
        "vehicle.entry_state" if text == "stationary" => "steady-state entry".into(),
        "vehicle.entry_state" => "equilibrium entry".into(),
        _ => format!("{key} = {text}"),
    }
}

/// A cell in words: "Example 1: Poor (ISO C) road, v0 = 10 m/s, a = 4 m/s², non-stationary inputs".
pub(super) fn cell_label(example: &str, overrides: &[(String, toml::Value)]) -> String {
    let settings: Vec<String> = overrides.iter().map(|(k, v)| setting(k, v)).collect();
    if settings.is_empty() {
        example_name(example)
    } else {
        format!("{}: {}", example_name(example), settings.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 27: Table S16's rows were labelled with raw TOML keys.
    #[test]
    fn cells_are_labelled_in_words_with_units() {
        let label = cell_label(
            "example1",
            &[
                ("road.class".into(), toml::Value::String("poor".into())),
                ("motion.initial_speed".into(), toml::Value::Float(10.0)),
                ("motion.acceleration".into(), toml::Value::Float(4.0)),
                ("road.input".into(), toml::Value::String("nonstationary".into())),
            ],
        );
        assert_eq!(label, "Example 1: Poor (ISO C) road, v0 = 10 m/s, a = 4 m/s², non-stationary inputs");
        assert!(!label.contains("motion."), "{label}");
        assert_eq!(figure_label("fig6a"), "Fig. 6(a)");
        assert_eq!(figure_label("fig2cd"), "Fig. 2(c, d)");
        assert_eq!(figure_label("fig12"), "Fig. 12");
    }
}
