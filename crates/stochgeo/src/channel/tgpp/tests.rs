//! The 3GPP TR 36.777 formulas against values computed by hand from the report's tables (as
//! quoted by `ardihikaru/ai-wireless-spring-2020`, HW_02, and NIST's implementation; the
//! arithmetic of each value is written out in the test's doc comment, done independently in
//! double precision with Python's `math`).

use super::*;

/// The carrier of the absolute losses below (GHz) and its free-space loss at 1 m,
/// 20 log₁₀(4π·2e9/c) = 38.468383135 dB: relative loss = absolute − 38.468383135.
const FSPL_1M_2GHZ: f64 = 38.468_383_135_162_995;

/// Table B-1 by hand:
/// * UMa-AV, h = 50 m: p₁ = 4300·log₁₀50 − 3800 = 3505.5710186, d₁ = max(460·log₁₀50 − 700,
///   18) = 81.526202; at d_2D = 500 m: P = 81.526202/500 + e^{−500/3505.5710186}·(1 −
///   81.526202/500) = 0.88874851224; at 50 m ≤ d₁: 1; at h = 150 m (> 100 m): 1.
/// * UMi-AV, h = 100 m: p₁ = 233.98·2 − 0.95 = 467.01, d₁ = 294.05·2 − 432.94 = 155.16; at
///   300 m: 155.16/300 + e^{−300/467.01}·(1 − 155.16/300) = 0.77117045919; at 10 m ≤ d₁: 1
///   (the clamp the NIST code omits: its formula gives 9.26 there).
/// * RMa-AV, h = 30 m: p₁ = max(15021·log₁₀30 − 16053, 1000) = 6134.8383671, d₁ =
///   max(1350.8·log₁₀30 − 1602, 18) = 393.29539088; at 2000 m: 0.77650752095; at h = 60 m
///   (> 40 m): 1.
#[test]
fn los_probability_matches_table_b1_by_hand() {
    let cases = [
        (AerialScenario::UmaAv, 500.0, 50.0, 0.888_748_512_240_812_3),
        (AerialScenario::UmaAv, 50.0, 50.0, 1.0),
        (AerialScenario::UmaAv, 500.0, 150.0, 1.0),
        (AerialScenario::UmiAv, 300.0, 100.0, 0.771_170_459_187_353_4),
        (AerialScenario::UmiAv, 10.0, 100.0, 1.0),
        (AerialScenario::RmaAv, 2000.0, 30.0, 0.776_507_520_950_170_2),
        (AerialScenario::RmaAv, 2000.0, 60.0, 1.0),
    ];
    for (s, d, h, want) in cases {
        let got = s.los_probability(d, h);
        assert!(
            (got - want).abs() < 1e-12,
            "{s} d = {d}, h = {h}: {got} vs {want}"
        );
    }
}

/// Table B-2 by hand at h = 100 m, d₃D = 500 m, f_c = 2 GHz (absolute losses, dB):
/// * UMa-AV LoS: 28 + 22·log₁₀500 + 20·log₁₀2 = 93.397940009;
/// * UMa-AV NLoS: −17.5 + (46 − 7·2)·log₁₀500 + 20·log₁₀(40π·2/3) = 107.32941224;
/// * UMi-AV LoS: max(FSPL = 20·log₁₀(4π·500·2e9/c) = 92.447783222, 30.9 + (22.25 −
///   0.5·2)·log₁₀500 + 20·log₁₀2 = 94.273712505) = 94.273712505;
/// * UMi-AV NLoS: max(94.273712505, 32.4 + (43.2 − 7.6·2)·log₁₀500 + 20·log₁₀2) =
///   113.99176003;
/// * RMa-AV LoS: max(23.9 − 1.8·2, 20)·log₁₀500 + 20·log₁₀(40π·2/3) = 93.251463187;
/// * RMa-AV NLoS: max(93.251463187, −12 + (35 − 5.3·2)·log₁₀500 + 20·log₁₀(40π·2/3) =
///   92.317240205) = 93.251463187 (the LoS branch).
///
/// The library's losses are relative to free space at 1 m: + 38.468383135 gives the
/// absolute loss at 2 GHz.
#[test]
fn path_loss_matches_table_b2_by_hand() {
    let cases = [
        (AerialScenario::UmaAv, true, 93.397_940_008_672_04),
        (AerialScenario::UmaAv, false, 107.329_412_238_080_89),
        (AerialScenario::UmiAv, true, 94.273_712_505_420_02),
        (AerialScenario::UmiAv, false, 113.991_760_034_688_16),
        (AerialScenario::RmaAv, true, 93.251_463_187_349_47),
        (AerialScenario::RmaAv, false, 93.251_463_187_349_47),
    ];
    for (s, los, want) in cases {
        let got = s.path_loss_db(los, 500.0, 100.0) + FSPL_1M_2GHZ;
        assert!(
            (got - want).abs() < 1e-9,
            "{s} los = {los}: {got} vs {want}"
        );
    }
}

/// The `max` of RMa-AV NLoS picks its branch by height, by hand at d₃D = 1000 m, 2 GHz: at
/// h = 15 m the NLoS branch −12 + (35 − 5.3·log₁₀15)·3 + 20·log₁₀(40π·2/3) = 112.76252108 beats
/// the LoS 103.81147930; at h = 300 m the LoS branch 98.462372099 beats 92.076144149.
#[test]
fn rma_nlos_takes_the_larger_branch() {
    let s = AerialScenario::RmaAv;
    let at = |h: f64| s.path_loss_db(false, 1000.0, h) + FSPL_1M_2GHZ;
    assert!((at(15.0) - 112.762_521_080_342_96).abs() < 1e-9);
    assert!((at(300.0) - 98.462_372_099_328_29).abs() < 1e-9);
}

/// Table B-3 by hand: UMa-AV LoS 4.64·e^{−0.0066·h} = 3.8065161186 (h = 30), 2.3981901920
/// (100), 1.2395078011 (200), NLoS 6; UMi-AV LoS max(5·e^{−0.01·h}, 2) = 3.7040911034 (30),
/// 2 (100: 5·e^{−1} = 1.84 < 2), NLoS 8; RMa-AV LoS 4.2·e^{−0.0046·h} = 3.6586145053 (30),
/// 2.6513913111 (100), NLoS 6.
#[test]
fn shadowing_matches_table_b3_by_hand() {
    let cases = [
        (AerialScenario::UmaAv, 30.0, 3.806_516_118_559_535_8, 6.0),
        (AerialScenario::UmaAv, 100.0, 2.398_190_192_041_484, 6.0),
        (AerialScenario::UmaAv, 200.0, 1.239_507_801_121_545_5, 6.0),
        (AerialScenario::UmiAv, 30.0, 3.704_091_103_408_589_3, 8.0),
        (AerialScenario::UmiAv, 100.0, 2.0, 8.0),
        (AerialScenario::RmaAv, 30.0, 3.658_614_505_332_353_3, 6.0),
        (AerialScenario::RmaAv, 100.0, 2.651_391_311_129_089, 6.0),
    ];
    for (s, h, los, nlos) in cases {
        assert!((s.shadowing_db(true, h) - los).abs() < 1e-12, "{s} h = {h}");
        assert_eq!(s.shadowing_db(false, h), nlos, "{s} h = {h}");
    }
}

/// The validity ranges are typed errors naming the parameter and the range.
#[test]
fn heights_outside_the_aerial_range_are_refused() {
    let e = AerialScenario::UmaAv
        .check_height(20.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("UMa-AV") && e.contains("(22.5, 300]"), "{e}");
    assert!(AerialScenario::UmaAv.check_height(22.5).is_err());
    assert!(AerialScenario::UmaAv.check_height(300.0).is_ok());
    assert!(AerialScenario::RmaAv.check_height(10.5).is_ok());
    assert!(AerialScenario::RmaAv.check_height(301.0).is_err());
    assert_eq!(
        "umi-av".parse::<AerialScenario>().unwrap(),
        AerialScenario::UmiAv
    );
    assert!("uma".parse::<AerialScenario>().is_err());
}
