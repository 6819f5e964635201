//! The ARCHITECTURE.md recipes, done once through the public extension points.
//!
//! "How to add a controller": a controller is a type implementing [`tiltlab_sim::Controller`]
//! (its own file); [`Scenario::run_one_with`] runs any such controller on a scenario's loop, so
//! the test below runs a new controller end to end without adding a fake variant to the shipped
//! [`tiltlab_scenario::ControllerKind`] (whose arms live in `tiltlab-control/src/choice.rs`).
//!
//! "How to add a preset": the octarotor of App. A was added to [`tiltlab_model::Preset`] by the
//! recipe (a constants function, a variant, its `info` arm and its `all()` entry); the test below
//! checks that a scenario and the model agree on it with no other change.

use nalgebra::{DMatrix, DVector};
use tiltlab_model::{Platform, Preset, presets};
use tiltlab_scenario::Scenario;
use tiltlab_sim::{Controller, ControllerError, Measurement};

/// Hover feed-forward: the constant input with F u = m g e₃ and M u = 0 (the least-norm
/// solution of the allocation (1.7)–(1.8) at level attitude); no feedback at all.
struct HoverFeedforward {
    u: Vec<f64>,
}

impl HoverFeedforward {
    fn new(platform: &Platform) -> Self {
        let a = platform.allocation_matrix();
        let a = DMatrix::from_iterator(a.nrows(), a.ncols(), a.iter().copied());
        let mut w = DVector::zeros(6);
        w[2] = platform.weight();
        let u = a
            .svd(true, true)
            .solve(&w, 1e-12)
            .expect("full-rank allocation");
        HoverFeedforward {
            u: u.iter().copied().collect(),
        }
    }
}

impl Controller for HoverFeedforward {
    fn n_inputs(&self) -> usize {
        self.u.len()
    }

    fn update(
        &mut self,
        _meas: &Measurement,
        _dt: f64,
        u_cmd: &mut [f64],
    ) -> Result<(), ControllerError> {
        u_cmd.copy_from_slice(&self.u);
        Ok(())
    }
}

const HOVER: &str = r#"
    name = "hover-feedforward"
    duration_s = 2.0
    [controller]
    kind = "hc"
    [trajectory]
    kind = "hover"
    position_m = [0.0, 0.0, 1.0]
    [sensors]
    noise = "none"
    delay_s = 0.0
    [plant]
    ground_contact = false
"#;

#[test]
fn a_new_controller_runs_a_scenario_through_the_controller_seam() {
    let mut sc = Scenario::from_toml(HOVER, "hover.toml").expect("parses");
    sc.loop_config.initial.p.z = 1.0;
    let mut ff = HoverFeedforward::new(&sc.platform);
    let out = sc.run_one_with(&mut ff, 0, false).expect("runs");
    assert!(out.divergence.is_none(), "{:?}", out.divergence);
    // Exact feed-forward, no disturbance: the platform stays where it started.
    assert!(out.indexes.e_p_mean_m < 1e-6, "{:?}", out.indexes);
    // A controller with the wrong input count is refused by the loop, not run.
    let mut wrong = HoverFeedforward { u: vec![0.0; 4] };
    assert!(sc.run_one_with(&mut wrong, 0, false).is_err());
}

#[test]
fn a_new_preset_is_usable_by_scenarios_with_no_other_change() {
    let text = HOVER.replace(
        "[controller]",
        "[platform]\npreset = \"octarotor\"\nalpha_deg = 30.0\nbeta_deg = 5.0\n[controller]",
    );
    let sc = Scenario::from_toml(&text, "octa.toml").expect("parses");
    let model = presets::octarotor(30f64.to_radians(), 5f64.to_radians()).expect("valid");
    assert_eq!(sc.platform, model);
    assert_eq!(sc.platform.n_rotors(), 8);
    assert_eq!("octarotor".parse::<Preset>(), Ok(Preset::Octarotor));
    // Overrides apply on top of the preset and nothing else changes.
    let heavier = text.replace("beta_deg = 5.0", "beta_deg = 5.0\nmass_kg = 4.0");
    let sc = Scenario::from_toml(&heavier, "octa.toml").expect("parses");
    assert_eq!(sc.platform, model.with_mass(4.0).expect("valid"));
}

#[test]
fn a_scenario_platform_is_its_preset_plus_its_overrides() {
    for &preset in Preset::all() {
        let text = HOVER.replace(
            "[controller]",
            &format!("[platform]\npreset = \"{preset}\"\nu_max_hz2 = 9000.0\n[controller]"),
        );
        let sc = Scenario::from_toml(&text, "p.toml").expect("parses");
        let c = preset.constants();
        let (alpha, beta) = c.angles.unwrap_or((25f64.to_radians(), 10f64.to_radians()));
        let expected = c.builder(alpha, beta).u_max(9000.0).build().expect("valid");
        assert_eq!(sc.platform, expected, "{preset}");
    }
    let bad = HOVER.replace(
        "[controller]",
        "[platform]\npreset = \"quad\"\n[controller]",
    );
    let e = Scenario::from_toml(&bad, "p.toml").expect_err("unknown preset");
    assert!(e.to_string().starts_with("p.toml:"), "{e}");
    assert!(e.to_string().contains("`ch4`"), "{e}");
}
