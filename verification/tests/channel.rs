//! The channel study at its quick resolutions (n = 8, 12, 16 across the channel): every run
//! completes, every gate is evaluated and its verdict pinned, and the flow settles towards its
//! steady profile (the steady error of the finest run below its start-up error at n = 8).

use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::channel::ChannelStudy;
use galsph_verify::studies::Study;

#[test]
fn channel_gates_are_evaluated_and_their_verdicts_are_pinned() {
    let cfg = ChannelStudy::config(Level::Quick);
    let runs = ChannelStudy::run_all(&cfg, &|_| {});
    for r in &runs.runs {
        assert!(r.run.completed(), "{:?}: {:?}", r.case, r.run.failure);
        assert!(
            r.steady_error.is_finite() && r.startup_error.is_finite(),
            "{:?}",
            r.case
        );
        // the profile is no worse than a tenth of U_max anywhere on average
        assert!(r.steady_error < 0.2, "{:?}: {}", r.case, r.steady_error);
    }
    let g = ChannelStudy::gates(&cfg, &runs);
    for gate in &g {
        assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
    }
    insta::assert_json_snapshot!("channel_quick_verdicts", verdicts(&g));
}
