//! `tiltlab obj`: Wavefront OBJ export of F_B or F𝒰.

use anyhow::{Context, Result};
use tiltlab_polytope::zonotope::{unconstrained_polytope, unconstrained_polytope_hull};
use tiltlab_polytope::{Method, zero_moment_polytope};

use crate::cli::{ObjArgs, PolytopeKind};
use crate::output::Output;
use crate::params::Resolved;

/// Runs the subcommand.
///
/// # Errors
/// Invalid parameters, an unwritable output, or a polytope construction failure.
pub fn run(args: &ObjArgs) -> Result<()> {
    let params = Resolved::from_args(&args.platform);
    let (a_deg, b_deg) = (args.angles.alpha_deg, args.angles.beta_deg);
    let platform = params.platform(a_deg.to_radians(), b_deg.to_radians())?;
    let mut out = Output::create(&args.out)?;
    let built = match (args.polytope, args.method.method()) {
        (PolytopeKind::ZeroMoment, m) => zero_moment_polytope(&platform, m).map(|z| z.polytope),
        (PolytopeKind::Unconstrained, Method::Exact) => unconstrained_polytope(&platform),
        (PolytopeKind::Unconstrained, Method::Hull) => {
            unconstrained_polytope_hull(&platform).map(|(p, _)| p)
        }
    };
    let name = match args.polytope {
        PolytopeKind::ZeroMoment => "F_B",
        PolytopeKind::Unconstrained => "F𝒰",
    };
    let polytope = match built {
        Ok(p) => p,
        Err(e) => {
            out.abandon();
            return Err(e)
                .with_context(|| format!("cannot build {name} at α = {a_deg}°, β = {b_deg}°"));
        }
    };
    out.write_all(polytope.to_obj().as_bytes())?;
    out.finish()?;
    let dim = polytope
        .dim()
        .map_or_else(|| "empty".to_string(), |d| format!("{d}-dimensional"));
    eprintln!(
        "wrote {name} ({dim}, {} vertices, {} facets, volume {} N³) to {}",
        polytope.vertices().len(),
        polytope.facets().len(),
        polytope.volume(),
        out.describe()
    );
    match polytope.dim() {
        Some(3) => {}
        Some(2) => eprintln!("warning: {name} is flat: the OBJ holds a single polygon"),
        _ => eprintln!("warning: {name} has no area: the OBJ holds no face"),
    }
    Ok(())
}
