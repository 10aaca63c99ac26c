//! The control case studies as the CLI, xtask and Python call them: what they report does not
//! depend on the output step, and the speed limit holds.
#![allow(missing_docs)]

use uavcomp::scenarios::{formation_case_study, formation_settling_time, tracking_case_study};

#[test]
fn tracking_case_study_reports_the_same_whatever_the_output_step() {
    // Read off the recorded samples instead, the same run gives 0.96 / 0.9 / 0.5 / 0.0 s for
    // dt_out 0.02 / 0.1 / 0.5 / 1.
    let base = tracking_case_study(1, 0.02).unwrap();
    for dt_out in [0.1, 0.5, 1.0] {
        let s = tracking_case_study(1, dt_out).unwrap();
        assert!(
            (s.velocity_settling_s - base.velocity_settling_s).abs() < 1e-9,
            "dt_out {dt_out}: {} vs {}",
            s.velocity_settling_s,
            base.velocity_settling_s
        );
        for (a, b) in s.turn_settling_s.iter().zip(&base.turn_settling_s) {
            assert!((a - b).abs() < 1e-9, "dt_out {dt_out}: {a} vs {b}");
        }
        // Theorem 2's sup norms come from the steps too.
        assert_eq!(s.theorem2_inputs, base.theorem2_inputs, "dt_out {dt_out}");
        assert_eq!(s.theorem2_along, base.theorem2_along);
    }
    assert!(
        base.velocity_settling_s > 0.0,
        "{}",
        base.velocity_settling_s
    );
    assert!(base.run.max_speed <= 20.0 * (1.0 + 1e-12));
}

#[test]
fn formation_case_study_reports_the_same_whatever_the_output_step() {
    // Read off the recorded samples instead: 466.3 / 466 / 460 s for dt_out 0.1 / 1 / 10.
    let a = formation_case_study(1, 1.0).unwrap();
    let b = formation_case_study(1, 10.0).unwrap();
    assert!(
        (a.velocity_settling_s - b.velocity_settling_s).abs() < 1e-4,
        "{} vs {}",
        a.velocity_settling_s,
        b.velocity_settling_s
    );
    assert!(a.run.max_speed <= 20.0 * (1.0 + 1e-12));
    // The settling-vs-speed-limit study measures the same way.
    let c = formation_settling_time(1, 20.0, 800.0).unwrap();
    assert!((c - a.velocity_settling_s).abs() < 1e-4, "{c}");
}
