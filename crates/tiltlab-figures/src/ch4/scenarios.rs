//! The Chapter 4 inputs: the shipped scenario files, the controller and drag names shown in the
//! outputs, and the three architectures (FC-ideal, FC, HC).

use crate::FigureError;
use tiltlab_scenario::{ControllerKind, Scenario};
use tiltlab_sim::wind::{DragLaw, WindConfig};

/// A scenario file shipped in `scenarios/`, compiled in.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Source {
    /// Path relative to the repository root (for messages and notes).
    pub file: &'static str,
    /// The file's text.
    pub text: &'static str,
}

/// Scenario A (no wind, HC).
pub(crate) const SCENARIO_A: Source = Source {
    file: "scenarios/ch4-a.toml",
    text: include_str!("../../../../scenarios/ch4-a.toml"),
};

/// Scenario B (wind, HC; the drag law is whatever the file says).
pub(crate) const SCENARIO_B: Source = Source {
    file: "scenarios/ch4-b.toml",
    text: include_str!("../../../../scenarios/ch4-b.toml"),
};

/// Scenario B with quadratic drag (supplementary).
pub(crate) const SCENARIO_B_QUADRATIC: Source = Source {
    file: "scenarios/ch4-b-quadratic.toml",
    text: include_str!("../../../../scenarios/ch4-b-quadratic.toml"),
};

/// Scenario C (yaw ramps, HC).
pub(crate) const SCENARIO_C: Source = Source {
    file: "scenarios/ch4-c.toml",
    text: include_str!("../../../../scenarios/ch4-c.toml"),
};

/// FC-ideal on scenario A (no delay, no noise).
pub(crate) const SCENARIO_FC_IDEAL: Source = Source {
    file: "scenarios/ch4-fc-ideal.toml",
    text: include_str!("../../../../scenarios/ch4-fc-ideal.toml"),
};

/// Parses `src`; `controller` overrides the file's controller.
pub(crate) fn load(
    src: Source,
    controller: Option<ControllerKind>,
) -> Result<Scenario, FigureError> {
    let mut sc = Scenario::from_toml(src.text, src.file)?;
    if let Some(c) = controller {
        sc.controller.kind = c;
    }
    Ok(sc)
}

/// Short name of a controller kind.
pub(crate) fn controller_name(c: ControllerKind) -> &'static str {
    c.label()
}

/// The force law of a wind configuration, in words.
pub(crate) fn drag_description(w: &WindConfig) -> String {
    if !w.force_enabled {
        return "no aerodynamic force".into();
    }
    match w.drag {
        DragLaw::Quadratic { cd } => {
            format!("quadratic drag F = ½ρ C_d A ‖d_w‖ d_w with C_d = {cd}")
        }
        DragLaw::ThesisLinear => "the thesis's linear law F = ρ A d_w".into(),
        other => format!("{other:?}"),
    }
}

/// Stable short name of the drag law (for JSON facts).
pub(crate) fn drag_key(w: &WindConfig) -> String {
    if !w.force_enabled {
        return "none".into();
    }
    match w.drag {
        DragLaw::Quadratic { cd } => format!("quadratic(cd={cd})"),
        DragLaw::ThesisLinear => "thesis-linear".into(),
        other => format!("{other:?}"),
    }
}

/// How one architecture is labelled and coloured in the pictures.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Arch {
    /// Display name ("FC-ideal").
    pub name: &'static str,
    /// Column prefix in data files ("fc_ideal").
    pub key: &'static str,
    /// Palette index.
    pub color: usize,
}

/// FC without delay and noise.
pub(crate) const FC_IDEAL: Arch = Arch {
    name: "FC-ideal",
    key: "fc_ideal",
    color: 2,
};

/// FC.
pub(crate) const FC: Arch = Arch {
    name: "FC",
    key: "fc",
    color: 0,
};

/// HC.
pub(crate) const HC: Arch = Arch {
    name: "HC",
    key: "hc",
    color: 1,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_scenarios_parse() {
        for src in [
            SCENARIO_A,
            SCENARIO_B,
            SCENARIO_B_QUADRATIC,
            SCENARIO_C,
            SCENARIO_FC_IDEAL,
        ] {
            load(src, None).unwrap_or_else(|e| panic!("{}: {e}", src.file));
        }
    }
}
