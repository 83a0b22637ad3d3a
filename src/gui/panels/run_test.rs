//! The run test (the paper's section 3.2).

const RUN_TEST_HELP: &str = "Run test: the series is cut into segments and each segment's variance is compared with a threshold; a stationary series gives a random-looking sequence of above/below signs. Too few runs (long stretches) or too many (alternation) reject stationarity at the chosen significance.";

/// The run test's counts, bounds and verdict.
pub(super) fn run_test_section(a: &crate::core::session::AnalyzeReport, ui: &mut egui::Ui) {
    ui.heading("Run test").on_hover_text(RUN_TEST_HELP);
    let st = &a.stationarity;
    ui.label(format!(
        "r = {} (n+ {}, n− {}), bounds ({}, {}): {}",
        st.runs,
        st.n_plus,
        st.n_minus,
        st.lower.map(|v| v.to_string()).unwrap_or("none".into()),
        st.upper.map(|v| v.to_string()).unwrap_or("none".into()),
        if st.stationary {
            "stationary"
        } else {
            "not stationary"
        }
    ))
    .on_hover_text(RUN_TEST_HELP);
}
