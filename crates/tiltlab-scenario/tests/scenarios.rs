//! Scenario files: the shipped ones parse, malformed ones are located, campaigns are
//! deterministic across thread counts and shard/merge.

use tiltlab_scenario::records::{parse_runs_csv, runs_csv};
use tiltlab_scenario::{ControllerKind, Scenario, ScenarioError};
use tiltlab_sim::montecarlo::{Shard, merge, summarize};
use tiltlab_sim::wind::DragLaw;

const SHIPPED: [(&str, &str); 5] = [
    ("ch4-a.toml", include_str!("../../../scenarios/ch4-a.toml")),
    ("ch4-b.toml", include_str!("../../../scenarios/ch4-b.toml")),
    ("ch4-c.toml", include_str!("../../../scenarios/ch4-c.toml")),
    (
        "ch4-fc-ideal.toml",
        include_str!("../../../scenarios/ch4-fc-ideal.toml"),
    ),
    (
        "ch4-b-quadratic.toml",
        include_str!("../../../scenarios/ch4-b-quadratic.toml"),
    ),
];

#[test]
fn shipped_scenarios_parse_with_the_thesis_settings() {
    for (name, text) in SHIPPED {
        let sc = Scenario::from_toml(text, name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(sc.loop_config.sensors.rate_hz, 100.0, "{name}");
        assert!(sc.loop_config.saturate, "{name}");
        assert!(sc.loop_config.ground_contact, "{name}");
        assert_eq!(sc.loop_config.t_end, 60.0, "{name}");
    }
    let b = Scenario::from_toml(SHIPPED[1].1, "ch4-b.toml").expect("parses");
    assert!(b.loop_config.wind.turbulence_enabled && b.loop_config.wind.shear_enabled);
    assert_eq!(b.loop_config.wind.w20, 10.0);
    let gust = b.loop_config.wind.gust.expect("gust");
    assert_eq!((gust.t_start, gust.t_rise), (25.0, 2.0));
    assert_eq!(b.loop_config.wind.drag, DragLaw::ThesisLinear);
    let bq = Scenario::from_toml(SHIPPED[4].1, "ch4-b-quadratic.toml").expect("parses");
    assert_eq!(bq.loop_config.wind.drag, DragLaw::Quadratic { cd: 1.0 });
    let ideal = Scenario::from_toml(SHIPPED[3].1, "ch4-fc-ideal.toml").expect("parses");
    assert_eq!(ideal.controller.kind, ControllerKind::Fc);
    assert_eq!(ideal.loop_config.sensors.delay_s, 0.0);
    let a = Scenario::from_toml(SHIPPED[0].1, "ch4-a.toml").expect("parses");
    assert_eq!(a.loop_config.sensors.delay_s, 0.012);
    assert!(!a.loop_config.wind.force_enabled);
}

fn parse_err(text: &str) -> (usize, usize, String) {
    match Scenario::from_toml(text, "s.toml") {
        Err(ScenarioError::Parse {
            file,
            line,
            column,
            message,
        }) => {
            assert_eq!(file, "s.toml");
            (line, column, message)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

const MINIMAL: &str = "name = \"t\"\nduration_s = 1.0\n[controller]\nkind = \"hc\"\n[trajectory]\nkind = \"ch4-ab\"\n";

#[test]
fn parse_errors_carry_line_and_column() {
    // Malformed TOML.
    let (l, c, _) = parse_err("name = \"t\"\nduration_s = = 1\n");
    assert_eq!((l, c), (2, 14));
    // Wrong type.
    let (l, c, m) = parse_err(&MINIMAL.replace("duration_s = 1.0", "duration_s = \"x\""));
    assert_eq!(l, 2, "{m}");
    assert_eq!(c, 14, "{m}");
    // Unknown key (a typo).
    let text = format!("{MINIMAL}[sensors]\nrate_hz = 100.0\ndelay = 0.01\n");
    let (l, c, m) = parse_err(&text);
    assert_eq!((l, c), (9, 1), "{m}");
    assert!(m.contains("delay"), "{m}");
    // Unknown enum value.
    let (l, _, m) = parse_err(&MINIMAL.replace("kind = \"hc\"", "kind = \"pid\""));
    assert_eq!(l, 4, "{m}");
    // Missing table.
    let (_, _, m) = parse_err("name = \"t\"\nduration_s = 1.0\n");
    assert!(m.contains("controller"), "{m}");
    // Display form is file:line:column.
    let e = Scenario::from_toml("x = [", "bad.toml").expect_err("malformed");
    assert!(e.to_string().starts_with("bad.toml:1:"), "{e}");
}

#[test]
fn out_of_range_values_name_the_field() {
    for (from, to, field) in [
        ("duration_s = 1.0", "duration_s = -1.0", "duration_s"),
        (
            "[trajectory]",
            "[platform]\nmass_kg = -3.0\n[trajectory]",
            "platform",
        ),
        (
            "[trajectory]",
            "[sensors]\ndelay_s = 0.0125\n[trajectory]",
            "sensors.delay_s",
        ),
        (
            "[trajectory]",
            "[controller.hc]\nk_pd = -1.0\n[trajectory]",
            "controller.hc",
        ),
    ] {
        let text = MINIMAL.replace(from, to);
        match Scenario::from_toml(&text, "s.toml") {
            Err(ScenarioError::Invalid { field: f, .. }) => {
                assert!(f.starts_with(field), "{f} vs {field}")
            }
            other => panic!("{to}: {other:?}"),
        }
    }
}

fn small_campaign() -> Scenario {
    let mut sc = Scenario::from_toml(SHIPPED[1].1, "ch4-b.toml").expect("parses");
    sc.loop_config.t_end = 3.0;
    sc.runs = 6;
    sc
}

#[test]
fn campaign_is_identical_at_one_and_two_threads_and_after_shard_merge() {
    let sc = small_campaign();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("pool")
    };
    let one = pool(1).install(|| sc.campaign(Shard::ALL, || {}).expect("runs"));
    let two = pool(2).install(|| sc.campaign(Shard::ALL, || {}).expect("runs"));
    assert_eq!(one, two);
    assert_eq!(one.len(), 6);
    // Runs differ from each other (noise and turbulence streams are per run).
    assert_ne!(one[0].indexes, one[1].indexes);
    // Three shards, written as CSV text and read back, merged in scrambled order.
    let shards: Vec<_> = (0..3)
        .map(|i| {
            let recs = pool(2).install(|| {
                sc.campaign(Shard::new(i, 3).expect("shard"), || {})
                    .expect("runs")
            });
            parse_runs_csv(&runs_csv(&recs), "shard.csv").expect("round trip")
        })
        .collect();
    let merged = merge(vec![
        shards[1].clone(),
        shards[2].clone(),
        shards[0].clone(),
    ])
    .expect("disjoint");
    assert_eq!(merged, one);
    assert_eq!(summarize(&merged), summarize(&one));
}

#[test]
fn fc_rate_map_and_transition_options_parse() {
    let text = MINIMAL.replace(
        "[trajectory]\nkind = \"ch4-ab\"\n",
        "[controller.fc]\nrate_map = \"thesis-literal\"\n[trajectory]\nkind = \"ch4-ab\"\ntransition_s = 1.5\n",
    );
    let sc = Scenario::from_toml(&text, "s.toml").expect("parses");
    assert_eq!(
        sc.controller.fc.rate_map,
        Some(tiltlab_control::flatness::AngularRateMap::ThesisLiteral)
    );
    let fc = sc
        .controller
        .fc
        .resolve(&sc.platform)
        .expect("default weights");
    assert_eq!(
        fc.rate_map,
        tiltlab_control::flatness::AngularRateMap::ThesisLiteral
    );
    assert_eq!(
        sc.reference,
        tiltlab_control::trajectory::PoseReference::ch4_scenario_ab_with_transition(1.5)
            .expect("valid")
    );
    let bad = MINIMAL.replace(
        "kind = \"ch4-ab\"\n",
        "kind = \"ch4-ab\"\ntransition_s = 9.0\n",
    );
    assert!(matches!(
        Scenario::from_toml(&bad, "s.toml"),
        Err(ScenarioError::Invalid { .. })
    ));
}
